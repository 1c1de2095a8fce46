#pragma once
// What the control thread publishes for status queries: single writer (the control thread),
// relaxed atomics, read from any thread. Values of different channels may come from adjacent
// periods; status needs no more.

#include <array>
#include <atomic>
#include <cstdint>

#include "rispa/daemon/configuration.hpp"
#include "rispa/daemon/fault.hpp"
#include "rispa/daemon/state_machine.hpp"

namespace rispa::daemon {

template <typename T>
class Relaxed {
 public:
  void set(T value) noexcept { value_.store(value, std::memory_order_relaxed); }
  [[nodiscard]] T get() const noexcept { return value_.load(std::memory_order_relaxed); }

 private:
  std::atomic<T> value_{};
};

inline constexpr int kStartedPeriodBits = 40;
[[nodiscard]] constexpr uint64_t started_program_word(uint32_t id, int64_t period) noexcept {
  return uint64_t{id} << kStartedPeriodBits | (static_cast<uint64_t>(period) & ((uint64_t{1} << kStartedPeriodBits) - 1));
}
[[nodiscard]] constexpr uint32_t started_program_id(uint64_t word) noexcept {
  return static_cast<uint32_t>(word >> kStartedPeriodBits);
}
[[nodiscard]] constexpr int64_t started_program_period(uint64_t word) noexcept {
  return static_cast<int64_t>(word & ((uint64_t{1} << kStartedPeriodBits) - 1));
}

struct PublishedStatus {
  Relaxed<State> state;
  Relaxed<FaultMask> faults;         // latched since the last reset
  Relaxed<FaultMask> first_fault;    // the bit that tripped the safe state
  Relaxed<FaultMask> unhealthy;      // what self-test is still waiting for
  Relaxed<uint32_t> fault_channel;   // HCS (1-based) of the first fault, 0 if none applies
  Relaxed<double> fault_value;       // the value that tripped the envelope guard
  Relaxed<double> fault_time_s;
  Relaxed<uint64_t> ticks;
  Relaxed<double> time_s;
  Relaxed<double> program_time_s;
  Relaxed<ProgramKind> program_kind;
  Relaxed<bool> program_loaded;
  // The program running and the loop period it started at as one word (id << 40 | period, see
  // started_program_word()), so a reader never pairs one program's id with another's period.
  Relaxed<uint64_t> started_program;
  Relaxed<uint16_t> phase;           // the protocol phase running (1-based, 0: none)
  Relaxed<bool> valve_enable;
  Relaxed<bool> finished;            // the loop has ended (duration reached or shutdown)
  Relaxed<uint64_t> telemetry_pushed;
  Relaxed<uint64_t> log_dropped;
  std::array<Relaxed<double>, kMaxHcs> reference_mm;  // what the controller tracks
  std::array<Relaxed<double>, kMaxHcs> requested_mm;  // the program's reference
  std::array<Relaxed<double>, kMaxHcs> position_mm;
  std::array<Relaxed<double>, kMaxHcs> estimate_mm;
  std::array<Relaxed<double>, kMaxHcs> command_kpa;
  std::array<Relaxed<double>, kMaxHcs> pressure_kpa;
  std::array<Relaxed<double>, kMaxHcs> saturated_s;      // at the pressure limit since start
  std::array<Relaxed<double>, kMaxHcs> saturated_for_s;  // the current stretch at it
};

}  // namespace rispa::daemon
