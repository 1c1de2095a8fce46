#pragma once
// The daemon's operating states and their transitions, as a pure function so that every edge is
// unit-tested. Outputs are vented in every state but running and hold.
//
//   boot → self_test → idle ⇄ running → hold | idle (program end)
//   any state --fault--> safe (latched) --reset--> idle   (a failed self-test is a fault: Fault::self_test)

#include <cstdint>

namespace rispa::daemon {

enum class State : uint8_t { boot, self_test, idle, running, hold, safe };
enum class Event : uint8_t {
  self_test_started,
  self_test_passed,
  arm,            // start the loaded program (bumpless)
  disarm,         // back to idle, vented
  program_ended,  // the program reached its end: hold its last reference or go idle
  fault,
  reset,  // clear a latched safe state (the caller checks that nothing is still faulty)
};

struct Transition {
  State next;
  bool accepted;  // false: the event is not allowed in this state and nothing changes
};

// `end_holds`: the running program asks to hold its final reference when it ends (else idle).
[[nodiscard]] Transition next_state(State state, Event event, bool end_holds) noexcept;

// True when the state drives the valves (everything else vents with valve_enable low).
[[nodiscard]] constexpr bool is_actuating(State state) noexcept {
  return state == State::running || state == State::hold;
}

[[nodiscard]] const char* to_string(State state) noexcept;
[[nodiscard]] const char* to_string(Event event) noexcept;

}  // namespace rispa::daemon
