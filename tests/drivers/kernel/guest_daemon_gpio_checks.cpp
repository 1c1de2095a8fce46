// rispad's control loop driving and reading the gpio-sim lines (guest_gpio_rig.hpp): valve_enable
// goes high when the program is armed and low in the period an e-stop press (held, or pressed and
// released between two periods) reaches the loop, the safe state latches, and the status line
// toggles every period as the heartbeat.
#include <catch2/catch.hpp>

#include "guest_environment.hpp"
#include "guest_gpio_rig.hpp"
#include "rispa/daemon/fault.hpp"

using rispa::daemon::Fault;
using rispa::daemon::Request;
using rispa::daemon::State;
using namespace rispa::kernel_checks;

namespace {
constexpr const char* kProgram = R"({"type":"regulation","target_mm":[10],"time_s":60})";

void check_safe_and_vented(GpioSimRig& rig) {
  CHECK(rig.loop().state() == State::safe);
  CHECK(gpio_sim_level(kValveEnableLine) == 0);
  CHECK_FALSE(rig.loop().last_record().valve_enable);
  CHECK((rig.status().first_fault.get() & rispa::daemon::bit(Fault::estop)) != 0);
}

// From safe with the e-stop released: reset, then arm again; valve_enable high once running.
void reset_and_rearm(GpioSimRig& rig) {
  rig.step(2);  // the edges of the release are drained while safe
  const uint64_t reset = rig.mailbox().post(Request::reset);
  rig.step();
  REQUIRE(rig.mailbox().acknowledged(reset));
  REQUIRE(rig.loop().state() == State::idle);
  CHECK(gpio_sim_level(kValveEnableLine) == 0);
  const uint64_t arm = rig.mailbox().post(Request::arm);
  REQUIRE(rig.step_until(State::running, 100) > 0);
  REQUIRE(rig.mailbox().acknowledged(arm));
  CHECK(gpio_sim_level(kValveEnableLine) == 1);
}
}  // namespace

TEST_CASE(
    "gpio: the control loop drives valve_enable high on arm and low on an e-stop press (level and edge)") {
  require_gpio_sim();
  gpio_sim_pull(kEstopLine, true);  // released
  GpioSimRig rig(kProgram);
  CHECK(gpio_sim_level(kValveEnableLine) == 0);  // requested low, low through the self-test
  const int to_running = rig.step_until(State::running, 200);
  INFO("state " << rispa::daemon::to_string(rig.loop().state()) << ", faults "
                << rispa::daemon::describe_faults(rig.status().faults.get()));
  REQUIRE(to_running > 0);
  CHECK(gpio_sim_level(kValveEnableLine) == 1);
  rig.step(25);
  REQUIRE(rig.loop().state() == State::running);
  CHECK(gpio_sim_level(kValveEnableLine) == 1);

  SECTION("held press: safe in the next period, and reset refused while it is held") {
    gpio_sim_pull(kEstopLine, false);
    rig.step();
    check_safe_and_vented(rig);
    const uint64_t reset = rig.mailbox().post(Request::reset);
    rig.step();
    REQUIRE(rig.mailbox().acknowledged(reset));
    CHECK(rig.mailbox().last_refusal() == rispa::daemon::Refusal::faults_active);
    check_safe_and_vented(rig);
    gpio_sim_pull(kEstopLine, true);
    reset_and_rearm(rig);
  }
  SECTION("press released before the next period: the edges alone trip it") {
    gpio_sim_pull(kEstopLine, false);
    gpio_sim_pull(kEstopLine, true);
    rig.step();
    check_safe_and_vented(rig);
    CHECK_FALSE(rig.loop().measurement().estop.pressed);
    CHECK(rig.loop().measurement().estop.edge_events == 2);
    reset_and_rearm(rig);
  }
}

TEST_CASE("gpio: the status line toggles every period while the loop runs") {
  require_gpio_sim();
  gpio_sim_pull(kEstopLine, true);
  GpioSimRig rig(kProgram);
  CHECK(gpio_sim_level(kStatusLine) == 0);
  int previous = gpio_sim_level(kStatusLine);
  int toggles = 0;
  constexpr int kPeriods = 10;
  for (int i = 0; i < kPeriods; ++i) {
    rig.step();
    const int level = gpio_sim_level(kStatusLine);
    REQUIRE((level == 0 || level == 1));
    if (level != previous) ++toggles;
    previous = level;
  }
  CHECK(toggles == kPeriods);
  CHECK(rig.hardware().status().find("lines: gpio:") != std::string::npos);
}
