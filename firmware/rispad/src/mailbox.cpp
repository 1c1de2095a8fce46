#include "rispa/daemon/mailbox.hpp"

#include <memory>
#include <stdexcept>

namespace rispa::daemon {

const char* to_string(Refusal refusal) noexcept {
  switch (refusal) {
    case Refusal::none:
      return "";
    case Refusal::wrong_state:
      return "not allowed in the current state";
    case Refusal::no_program:
      return "no program loaded";
    case Refusal::faults_active:
      return "a fault is still active";
    case Refusal::busy:
      return "the control loop did not answer";
  }
  return "?";
}

Mailbox::~Mailbox() {
  free_retired();  // no other thread is left: whoever destroys the mailbox may drain it
  const std::unique_ptr<Program> pending(pending_.exchange(nullptr));
}

uint64_t Mailbox::post(Request request) noexcept {
  const uint64_t sequence = next_sequence_++;
  request_word_.store(sequence << 8 | static_cast<uint64_t>(request), std::memory_order_release);
  return sequence;
}

void Mailbox::post_program(std::unique_ptr<Program> program) {
  // The atomic slot holds a raw pointer; a program still in it was never taken and is freed here.
  const std::unique_ptr<Program> replaced(pending_.exchange(program.release(), std::memory_order_acq_rel));
}

void Mailbox::collect_retired() {
  const std::thread::id self = std::this_thread::get_id();
  std::thread::id owner{};
  if (!retired_consumer_.compare_exchange_strong(owner, self) && owner != self) {
    throw std::logic_error(
        "Mailbox::collect_retired called from a second thread: the retire ring has one consumer");
  }
  free_retired();
}

void Mailbox::free_retired() noexcept {
  while (auto program = retired_.try_pop()) {
    const std::unique_ptr<Program> owned(*program);  // the ring holds raw pointers: freed here
  }
}

Request Mailbox::take_request(uint64_t& sequence) noexcept {
  const uint64_t word = request_word_.load(std::memory_order_acquire);
  sequence = word >> 8;
  if (sequence == handled_sequence_) return Request::none;
  handled_sequence_ = sequence;
  return static_cast<Request>(word & 0xFFU);
}

void Mailbox::answer(uint64_t sequence, Refusal refusal) noexcept {
  refusal_.store(static_cast<uint8_t>(refusal), std::memory_order_release);
  acknowledged_.store(sequence, std::memory_order_release);
}

Program* Mailbox::take_program(int64_t period) noexcept {
  if (pending_.load(std::memory_order_relaxed) == nullptr || !can_retire()) return nullptr;
  // Taking it out makes it ours (the command side may replace, and free, only what is in the slot).
  Program* program = pending_.exchange(nullptr, std::memory_order_acq_rel);
  if (program == nullptr) return nullptr;
  if (program->start_period <= period) return program;
  // Not yet: put it back, unless a newer program took the slot meanwhile (that one replaces it).
  Program* empty = nullptr;
  if (!pending_.compare_exchange_strong(empty, program, std::memory_order_acq_rel)) (void)retire(program);
  return nullptr;
}

bool Mailbox::successor_missing() const noexcept {
  return successors_expected_.load(std::memory_order_acquire) &&
         pending_.load(std::memory_order_acquire) == nullptr;
}

}  // namespace rispa::daemon
