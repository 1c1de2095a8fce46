// After arming, the control thread never allocates: 10 000 virtual-time periods of the whole loop
// (mock drivers, simulated plant, controller, guard, telemetry push, log posts, watchdog kick),
// with a program switch, a stop into hold, faults and every run-time fault injection along the way, count zero
// heap allocations.

#include <memory>

#include <catch2/catch.hpp>

#include "alloc_counter.hpp"
#include "process.hpp"
#include "rispa/daemon/telemetry_record.hpp"
#include "rispa/service/notifier.hpp"
#include "sim_rig.hpp"

using rispa::daemon::State;

TEST_CASE("the control loop does not allocate after arming", "[daemon][alloc]") {
  rispa::testing::ScratchDir scratch;
  rispa::daemon::TelemetryWriter telemetry(scratch.file("t.csv"), rispa::daemon::telemetry_csv_format(5, true));
  rispa::service::Notifier notifier;
  rispa::daemon::LoopServices services;
  services.telemetry = &telemetry;
  services.notifier = &notifier;
  rispa::testing::SimRig rig(R"({"type":"peristalsis","frequency_hz":0.5,"amplitude_mm":15})", services);
  REQUIRE(rig.step_until(State::running, 100) > 0);
  const auto& configuration = rig.configuration();
  rispa::daemon::ProgramBuilder builder(configuration);
  const std::vector<double> here(configuration.hcs_count(), 5.0);
  auto next = builder.build(rispa::daemon::program_spec_from_json(
                                nlohmann::json::parse(R"({"type":"preset","name":"dyspepsia"})"), 5, "test"),
                            here);
  auto hold = builder.transition(here, here, 0.2, rispa::daemon::ProgramKind::peristalsis);
  hold->enter_hold = true;

  {  // the counter is live in this executable
    const rispa::testing::AllocationCounter probe;
    auto value = std::make_unique<int>(1);
    REQUIRE(probe.allocations() == 1);
  }
  uint64_t allocations = 0;
  const auto counted = [&](int periods) {
    const rispa::testing::AllocationCounter counter;
    rig.step(periods);
    allocations += counter.allocations();
  };
  counted(4000);
  rig.mailbox().post_program(std::move(next));  // built off the control thread, taken over between two ticks
  counted(3000);
  CHECK(rig.loop().state() == State::running);
  rig.mailbox().post_program(std::move(hold));
  counted(1000);
  CHECK(rig.loop().state() == State::hold);
  rig.sim().board().i2c("/dev/i2c-1").inject_nack(2);  // a fault: the safe path must not allocate either
  counted(2000);
  CHECK(rig.loop().state() == State::safe);
  // Run-time fault injection: the control thread takes the request and applies it itself.
  for (const auto& fault : rispa::daemon::sim_faults()) {
    rig.sim().sim_fault_requests()->post(fault.fault, 1);
    counted(2);
  }
  rig.mailbox().collect_retired();
  CHECK(rig.status().ticks.get() >= 10000);
  CHECK(allocations == 0);
}
