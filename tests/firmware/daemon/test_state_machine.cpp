#include <catch2/catch.hpp>

#include "rispa/daemon/state_machine.hpp"

using rispa::daemon::Event;
using rispa::daemon::next_state;
using rispa::daemon::State;

TEST_CASE("state machine: boot to running and back", "[daemon][state]") {
  auto t = next_state(State::boot, Event::self_test_started, true);
  REQUIRE(t.accepted);
  REQUIRE(t.next == State::self_test);
  t = next_state(t.next, Event::self_test_passed, true);
  REQUIRE(t.next == State::idle);
  t = next_state(t.next, Event::arm, true);
  REQUIRE(t.next == State::running);
  CHECK(next_state(State::running, Event::program_ended, true).next == State::hold);
  CHECK(next_state(State::running, Event::program_ended, false).next == State::idle);
  CHECK(next_state(State::running, Event::disarm, true).next == State::idle);
  CHECK(next_state(State::hold, Event::disarm, true).next == State::idle);
  CHECK(next_state(State::hold, Event::arm, true).next == State::running);
}

TEST_CASE("state machine: every state faults to safe, latched until reset", "[daemon][state]") {
  for (const State s :
       {State::boot, State::self_test, State::idle, State::running, State::hold, State::safe}) {
    const auto t = next_state(s, Event::fault, true);
    CHECK(t.accepted);
    CHECK(t.next == State::safe);
  }
  for (const Event e : {Event::arm, Event::disarm, Event::program_ended, Event::self_test_passed}) {
    const auto t = next_state(State::safe, e, true);
    CHECK_FALSE(t.accepted);
    CHECK(t.next == State::safe);
  }
  CHECK(next_state(State::safe, Event::reset, true).next == State::idle);
  CHECK(next_state(State::self_test, Event::fault, true).next == State::safe);  // a failed self-test
}

TEST_CASE("state machine: refused events leave the state unchanged", "[daemon][state]") {
  CHECK_FALSE(next_state(State::boot, Event::arm, true).accepted);
  CHECK_FALSE(next_state(State::self_test, Event::arm, true).accepted);
  CHECK_FALSE(next_state(State::idle, Event::reset, true).accepted);
  CHECK_FALSE(next_state(State::idle, Event::program_ended, true).accepted);
  CHECK_FALSE(next_state(State::running, Event::arm, true).accepted);
  CHECK(next_state(State::idle, Event::disarm, true).next == State::idle);
  CHECK_FALSE(rispa::daemon::is_actuating(State::idle));
  CHECK_FALSE(rispa::daemon::is_actuating(State::safe));
  CHECK(rispa::daemon::is_actuating(State::running));
  CHECK(rispa::daemon::is_actuating(State::hold));
}
