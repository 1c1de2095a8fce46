#pragma once
// Everything that crosses between the command side (socket thread, main thread) and the control
// thread, lock-free:
//   - one request at a time (arm, disarm, reset, shutdown) as a sequence-numbered atomic word,
//     answered through an acknowledgement word (the control thread never waits);
//   - a new program as an atomic pointer swap (the control thread takes it between two ticks, or at the
//     loop period its `start_period` names: a protocol's next phase is handed over ahead of its start);
//   - whether a protocol's next phases are to come (virtual time waits for one that is due rather than run
//     past it: ControlLoop, Program::successor_after_periods) and the sequence number of the latest telemetry
//     marker (`rispactl mark`; the text stays off the control thread);
//   - programs the control thread no longer uses, back through an SPSC ring to be freed off it
//     (the control thread never frees). The ring has exactly one consumer: the first thread that
//     calls collect_retired() (the daemon's supervising main thread) owns it; a call from any other
//     thread throws std::logic_error instead of racing it (a second consumer double-frees).

#include <atomic>
#include <cstdint>
#include <thread>

#include "rispa/daemon/program.hpp"
#include "rispa/service/spsc_ring.hpp"

namespace rispa::daemon {

enum class Request : uint8_t { none, arm, disarm, reset, shutdown };

// Why a request was refused (0: accepted).
enum class Refusal : uint8_t { none, wrong_state, no_program, faults_active, busy };
[[nodiscard]] const char* to_string(Refusal refusal) noexcept;

class Mailbox {
 public:
  Mailbox() = default;
  ~Mailbox();
  Mailbox(const Mailbox&) = delete;
  Mailbox& operator=(const Mailbox&) = delete;
  Mailbox(Mailbox&&) = delete;
  Mailbox& operator=(Mailbox&&) = delete;

  // ---- command side (one thread at a time: the caller serialises) ----
  // Returns the sequence number to wait for with acknowledged().
  uint64_t post(Request request) noexcept;
  [[nodiscard]] bool acknowledged(uint64_t sequence) const noexcept {
    return acknowledged_.load(std::memory_order_acquire) >= sequence;
  }
  [[nodiscard]] Refusal last_refusal() const noexcept {
    return static_cast<Refusal>(refusal_.load(std::memory_order_acquire));
  }
  // Hands a program over; a previous one the control thread has not taken yet is freed here.
  void post_program(std::unique_ptr<Program> program);
  // Whether programs announced by Program::successor_after_periods are to come (a protocol runs).
  void expect_successors(bool expected) noexcept {
    successors_expected_.store(expected, std::memory_order_release);
  }
  // The latest marker's sequence number (1, 2, ...), after its text is stored for the telemetry writer.
  void post_marker(uint64_t sequence) noexcept { marker_.store(sequence, std::memory_order_release); }
  // Frees what the control thread retired. Call regularly from one non-RT thread, always the same
  // (throws std::logic_error from another).
  void collect_retired();

  // ---- control thread ----
  // The pending request (none if already handled); call answer() after handling it.
  [[nodiscard]] Request take_request(uint64_t& sequence) noexcept;
  void answer(uint64_t sequence, Refusal refusal) noexcept;
  // The pending program (null if none, while no retire slot is free, or when it starts after `period`).
  Program* take_program(int64_t period) noexcept;
  // Whether successors are expected and none is pending (virtual time then waits for the one due).
  [[nodiscard]] bool successor_missing() const noexcept;
  [[nodiscard]] uint64_t marker() const noexcept { return marker_.load(std::memory_order_acquire); }
  // False when the retire ring is full: keep the program and try again next tick.
  bool retire(Program* program) noexcept { return program == nullptr || retired_.try_push(program); }
  // Whether a retire slot is free (take a new program only then).
  [[nodiscard]] bool can_retire() const noexcept { return retired_.size() < kRetireCapacity - 1; }

 private:
  void free_retired() noexcept;

  static constexpr std::size_t kRetireCapacity = 64;
  std::atomic<uint64_t> request_word_{0};  // sequence << 8 | request
  uint64_t next_sequence_ = 1;             // command side only
  uint64_t handled_sequence_ = 0;          // control thread only
  std::atomic<uint64_t> acknowledged_{0};
  std::atomic<uint8_t> refusal_{0};
  std::atomic<Program*> pending_{nullptr};
  std::atomic<bool> successors_expected_{false};
  std::atomic<uint64_t> marker_{0};
  service::SpscRing<Program*, kRetireCapacity> retired_;
  std::atomic<std::thread::id> retired_consumer_{};  // the one thread that pops retired_
};

}  // namespace rispa::daemon
