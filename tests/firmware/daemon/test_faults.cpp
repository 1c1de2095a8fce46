// Every fault the drivers can inject, during a running program: the period in which the driver
// reports it ends in the safe state with every channel vented and valve_enable low; the reason is
// in status and in the log; the safe state is latched until reset.

#include <catch2/catch.hpp>
#include <functional>
#include <string>

#include "sim_rig.hpp"

using rispa::daemon::Fault;
using rispa::daemon::State;
using rispa::testing::SimRig;

namespace {

struct FaultCase {
  const char* name;
  Fault expected;
  std::function<void(rispa::daemon::SimTransports&)> inject;
  std::function<void(rispa::daemon::SimTransports&)> clear;
  int max_periods;  // detection latency the driver needs (stuck: stuck_periods, heartbeat: timeout ...)
};

bool driver_reports_fault(const rispa::daemon::Measurement& m) {
  if (m.link != rispa::drivers::LinkStatus::ok || m.estop.trip()) return true;
  for (std::size_t i = 0; i < m.hcs_count; ++i) {
    if (m.sensor[i] != rispa::drivers::SensorStatus::ok || m.channel[i] != rispa::drivers::ChannelStatus::ok)
      return true;
  }
  return false;
}

void check_vented(SimRig& rig) {
  const auto& record = rig.loop().last_record();
  CHECK_FALSE(record.valve_enable);
  CHECK_FALSE(rig.sim().board().valve_enable().value());
  for (std::size_t i = 0; i < rig.configuration().hcs_count(); ++i) CHECK(record.command_kpa[i] == 0.0);
}

}  // namespace

TEST_CASE("faults during a running program end in the safe state within one period", "[daemon][faults]") {
  namespace sim = rispa::drivers::sim;
  const std::vector<FaultCase> cases = {
      {"sensor NACK", Fault::sensor_bus, [](auto& s) { s.board().i2c("/dev/i2c-1").inject_nack(3); }, nullptr,
       2},
      {"sensor stuck", Fault::sensor_stale,
       [](auto& s) {
         s.board().sensor(2).set_faults(sim::SensorFaults{true, false, false, false});
       },
       [](auto& s) { s.board().sensor(2).set_faults({}); }, 60},
      {"sensor disconnected", Fault::sensor_bus,
       [](auto& s) {
         s.board().sensor(1).set_faults(sim::SensorFaults{false, true, false, false});
       },
       [](auto& s) { s.board().sensor(1).set_faults({}); }, 2},
      {"sensor wrong ID", Fault::sensor_identity,
       [](auto& s) {
         s.board().sensor(3).set_faults(sim::SensorFaults{false, false, true, false});
       },
       [](auto& s) { s.board().sensor(3).set_faults({}); }, 60},
      {"sensor saturated", Fault::sensor_saturated,
       [](auto& s) {
         s.board().sensor(0).set_faults(sim::SensorFaults{false, false, false, true});
       },
       [](auto& s) { s.board().sensor(0).set_faults({}); }, 3},
      {"CAN bus-off", Fault::can_bus_off, [](auto& s) { s.board().can().set_bus_off(true); },
       [](auto& s) { s.board().can().set_bus_off(false); }, 2},
      {"lost heartbeat", Fault::heartbeat_lost, [](auto& s) { s.board().node().set_heartbeat_lost(true); },
       [](auto& s) { s.board().node().set_heartbeat_lost(false); }, 30},
      {"EMCY", Fault::valve_node_emcy, [](auto& s) { s.board().node().raise_emcy(0x5000, 0x01); },
       [](auto& s) { s.board().node().raise_emcy(0, 0); }, 3},
      {"ENOBUFS", Fault::actuation_missed, [](auto& s) { s.board().can().inject_enobufs(2); }, nullptr, 2},
      {"e-stop", Fault::estop, [](auto& s) { s.board().estop().drive(true); },
       [](auto& s) { s.board().estop().drive(false); }, 2},
      {"valve stuck open", Fault::valve_stuck_open, [](auto& s) { s.board().node().set_stuck_open(0, true); },
       [](auto& s) { s.board().node().set_stuck_open(0, false); }, 60},
  };
  for (const FaultCase& fault : cases) {
    SECTION(fault.name) {
      SimRig rig(R"({"type":"peristalsis","frequency_hz":0.5,"amplitude_mm":15})");
      REQUIRE(rig.step_until(State::running, 100) > 0);
      rig.step(100);  // 2 s into the wave: the valves are pressurised
      REQUIRE(rig.loop().state() == State::running);
      fault.inject(rig.sim());
      int periods = 0;
      bool reported = false;
      while (periods < fault.max_periods && !reported) {
        rig.step();
        ++periods;
        reported = driver_reports_fault(rig.loop().measurement()) || rig.loop().state() == State::safe;
      }
      INFO(fault.name << ": " << periods << " periods, state "
                      << rispa::daemon::to_string(rig.loop().state()));
      REQUIRE(reported);
      // The same period that saw the fault is already safe and vented.
      CHECK(rig.loop().state() == State::safe);
      check_vented(rig);
      const auto first = rig.status().first_fault.get();
      INFO("first fault: " << rispa::daemon::first_fault_name(first)
                           << ", all: " << rispa::daemon::describe_faults(rig.status().faults.get()));
      CHECK((rig.status().faults.get() & rispa::daemon::bit(fault.expected)) != 0);
      bool logged = false;
      for (const auto& line : rig.log_lines()) {
        if (line.find(std::string("fault ") + rispa::daemon::fault_name(fault.expected)) != std::string::npos)
          logged = true;
      }
      CHECK(logged);

      // Latched: it stays safe and vented, and arming is refused.
      rig.step(5);
      CHECK(rig.loop().state() == State::safe);
      check_vented(rig);
      const uint64_t arm = rig.mailbox().post(rispa::daemon::Request::arm);
      rig.step();
      CHECK(rig.mailbox().acknowledged(arm));
      CHECK(rig.mailbox().last_refusal() == rispa::daemon::Refusal::wrong_state);

      // Once the device is healthy again, reset returns to idle (vented).
      if (fault.clear) fault.clear(rig.sim());
      rig.step(50);
      const uint64_t reset = rig.mailbox().post(rispa::daemon::Request::reset);
      rig.step();
      CHECK(rig.mailbox().acknowledged(reset));
      INFO("reset refusal " << rispa::daemon::to_string(rig.mailbox().last_refusal()));
      CHECK(rig.loop().state() == State::idle);
      check_vented(rig);
    }
  }
}

TEST_CASE("reset is refused while the fault persists", "[daemon][faults]") {
  SimRig rig(R"({"type":"regulation","target_mm":[10],"time_s":2})");
  REQUIRE(rig.step_until(State::running, 100) > 0);
  rig.sim().board().estop().drive(true);
  rig.step();
  REQUIRE(rig.loop().state() == State::safe);
  const uint64_t reset = rig.mailbox().post(rispa::daemon::Request::reset);
  rig.step();
  REQUIRE(rig.mailbox().acknowledged(reset));
  CHECK(rig.mailbox().last_refusal() == rispa::daemon::Refusal::faults_active);
  CHECK(rig.loop().state() == State::safe);
}

TEST_CASE("envelope guard trips on a position outside the stroke", "[daemon][faults]") {
  SimRig rig(R"({"type":"regulation","target_mm":[10],"time_s":2})");
  REQUIRE(rig.step_until(State::running, 100) > 0);
  // Push HCS 2 past the stroke guard in the plant itself (a burst bellows, a wrong calibration).
  auto x = rig.sim().plant().state(1);
  x[0] = 0.030;
  rig.sim().plant().set_state(1, x);
  const int periods = rig.step_until(State::safe, 10);
  CHECK(periods > 0);
  CHECK(periods <= rig.configuration().daemon.limits.persistence_periods + 1);
  CHECK(rig.status().first_fault.get() == rispa::daemon::bit(Fault::envelope_stroke));
  CHECK(rig.status().fault_channel.get() == 2);
  check_vented(rig);
}
