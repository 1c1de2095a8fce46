#pragma once
// What the control thread publishes for status queries: single writer (the control thread),
// relaxed atomics, read from any thread. Values of different channels may come from adjacent
// periods; status needs no more.

#include <array>
#include <cstdint>

#include "drivers/hal/counter.hpp"
#include "rispa/daemon/can_bus_watch.hpp"
#include "rispa/daemon/configuration.hpp"
#include "rispa/daemon/fault.hpp"
#include "rispa/daemon/state_machine.hpp"

namespace rispa::daemon {

// The drivers' single-writer relaxed atomic: one class for every value published for status.
using drivers::Published;

inline constexpr int kStartedPeriodBits = 40;
[[nodiscard]] constexpr uint64_t started_program_word(uint32_t id, int64_t period) noexcept {
  return uint64_t{id} << kStartedPeriodBits |
         (static_cast<uint64_t>(period) & ((uint64_t{1} << kStartedPeriodBits) - 1));
}
[[nodiscard]] constexpr uint32_t started_program_id(uint64_t word) noexcept {
  return static_cast<uint32_t>(word >> kStartedPeriodBits);
}
[[nodiscard]] constexpr int64_t started_program_period(uint64_t word) noexcept {
  return static_cast<int64_t>(word & ((uint64_t{1} << kStartedPeriodBits) - 1));
}

struct PublishedStatus {
  Published<State> state;
  Published<FaultMask> faults;        // latched since the last reset
  Published<FaultMask> first_fault;   // the bit that tripped the safe state
  Published<FaultMask> unhealthy;     // what self-test is still waiting for
  Published<uint32_t> fault_channel;  // HCS (1-based) of the first fault, 0 if none applies
  Published<double> fault_value;      // the value that tripped the envelope guard
  Published<double> fault_time_s;
  Published<uint64_t> ticks;
  Published<double> time_s;
  Published<double> program_time_s;
  Published<ProgramKind> program_kind;
  Published<bool> program_loaded;
  // The program running and the loop period it started at as one word (id << 40 | period, see
  // started_program_word()), so a reader never pairs one program's id with another's period.
  Published<uint64_t> started_program;
  Published<uint16_t> phase;  // the protocol phase running (1-based, 0: none)
  Published<bool> valve_enable;
  Published<bool> finished;  // the loop has ended (duration reached or shutdown)
  Published<uint64_t> telemetry_pushed;
  Published<uint64_t> log_dropped;
  std::array<Published<double>, kMaxHcs> reference_mm;  // what the controller tracks
  std::array<Published<double>, kMaxHcs> requested_mm;  // the program's reference
  std::array<Published<double>, kMaxHcs> position_mm;
  std::array<Published<double>, kMaxHcs> estimate_mm;
  std::array<Published<double>, kMaxHcs> command_kpa;
  std::array<Published<double>, kMaxHcs> pressure_kpa;
  std::array<Published<double>, kMaxHcs> saturated_s;      // at the pressure limit since start
  std::array<Published<double>, kMaxHcs> saturated_for_s;  // the current stretch at it
  PublishedCanBus can;  // the one part the supervising thread writes (CanBusWatch)
};

}  // namespace rispa::daemon
