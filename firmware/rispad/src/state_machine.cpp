#include "rispa/daemon/state_machine.hpp"

namespace rispa::daemon {

Transition next_state(State state, Event event, bool end_holds) noexcept {
  const Transition refused{state, false};
  if (event == Event::fault) return {State::safe, true};
  switch (state) {
    case State::boot:
      return event == Event::self_test_started ? Transition{State::self_test, true} : refused;
    case State::self_test:
      if (event == Event::self_test_passed) return {State::idle, true};
      return refused;
    case State::idle:
      return event == Event::arm ? Transition{State::running, true} : refused;
    case State::running:
      if (event == Event::disarm) return {State::idle, true};
      if (event == Event::program_ended) return {end_holds ? State::hold : State::idle, true};
      return refused;
    case State::hold:
      if (event == Event::disarm) return {State::idle, true};
      // A new program started from hold starts from the measured state like any arming.
      if (event == Event::arm) return {State::running, true};
      return refused;
    case State::safe:
      return event == Event::reset ? Transition{State::idle, true} : refused;
  }
  return refused;
}

const char* to_string(State state) noexcept {
  switch (state) {
    case State::boot:
      return "boot";
    case State::self_test:
      return "self_test";
    case State::idle:
      return "idle";
    case State::running:
      return "running";
    case State::hold:
      return "hold";
    case State::safe:
      return "safe";
  }
  return "?";
}

const char* to_string(Event event) noexcept {
  switch (event) {
    case Event::self_test_started:
      return "self_test_started";
    case Event::self_test_passed:
      return "self_test_passed";
    case Event::arm:
      return "arm";
    case Event::disarm:
      return "disarm";
    case Event::program_ended:
      return "program_ended";
    case Event::fault:
      return "fault";
    case Event::reset:
      return "reset";
  }
  return "?";
}

}  // namespace rispa::daemon
