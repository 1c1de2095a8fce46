// After arming, the control thread never allocates: 10 000 virtual-time periods of the whole loop
// (mock drivers, simulated plant, controller, guard, telemetry push, log posts, watchdog kick),
// with a program switch, a stop into hold, faults and every run-time fault injection along the way, count
// zero heap allocations.

#include <algorithm>
#include <array>
#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <thread>

#include "alloc_counter.hpp"
#include "process.hpp"
#include "rispa/daemon/marker_book.hpp"
#include "rispa/daemon/subscriptions.hpp"
#include "rispa/daemon/telemetry_record.hpp"
#include "rispa/daemon/telemetry_summary.hpp"
#include "rispa/service/notifier.hpp"
#include "sim_rig.hpp"
#include "subscriber.hpp"

using rispa::daemon::State;

TEST_CASE("the control loop does not allocate after arming", "[daemon][alloc]") {
  rispa::testing::ScratchDir scratch;
  rispa::daemon::TelemetryWriter telemetry(scratch.file("t.csv"),
                                           rispa::daemon::telemetry_csv_format(5, true));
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

TEST_CASE("protocol phases switch at their period, vented and re-armed, without allocating",
          "[daemon][alloc][protocol]") {
  rispa::testing::ScratchDir scratch;
  rispa::daemon::MarkerBook markers;
  const auto configuration = rispa::testing::sim_configuration();
  rispa::daemon::TelemetrySummary summary(5, configuration.daemon.limits.p_max_kpa,
                                          configuration.daemon.loop.period_ns, 0.02);
  rispa::daemon::TelemetryWriter telemetry(
      scratch.file("t.csv"), rispa::daemon::telemetry_csv_format(5, true, {&markers, &summary}));
  rispa::daemon::LoopServices services;
  services.telemetry = &telemetry;
  rispa::testing::SimRig rig(R"({"type":"peristalsis","frequency_hz":0.5,"amplitude_mm":10})", services);
  REQUIRE(rig.step_until(State::running, 100) > 0);
  rispa::daemon::ProgramBuilder builder(configuration);
  const std::vector<double> rest(5, 0.0);
  const auto phase = [&](const char* json, uint16_t index, bool vented) {
    rispa::daemon::ProgramSpec spec;
    if (vented) {
      spec.kind = rispa::daemon::ProgramKind::rest;
      spec.duration_s = 100.0;
    } else {
      spec = rispa::daemon::program_spec_from_json(nlohmann::json::parse(json), 5, "test");
    }
    auto program = builder.build(spec, rest);
    program->phase = index;
    program->id = index;
    program->vented = vented;
    return program;
  };
  std::vector<std::unique_ptr<rispa::daemon::Program>> phases;
  phases.push_back(phase(R"({"type":"preset","name":"normal"})", 2, false));
  phases.push_back(phase("", 3, true));
  phases.push_back(phase(R"({"type":"regulation","target_mm":[6],"time_s":2})", 4, false));
  const auto slot = markers.add("meal");  // the text off the control thread; only its number goes through

  uint64_t allocations = 0;
  const auto counted_step = [&] {
    const rispa::testing::AllocationCounter counter;
    rig.step();
    allocations += counter.allocations();
  };
  for (auto& program : phases) {
    const uint16_t index = program->phase;
    const int64_t now = std::llround(rig.status().time_s.get() / 0.02);
    program->start_period = now + 200;
    rig.mailbox().post_program(std::move(program));
    int periods = 0;
    while (rispa::daemon::started_program_id(rig.status().started_program.get()) != index && periods < 400) {
      counted_step();
      ++periods;
    }
    INFO("phase " << index);
    CHECK(periods == 200);  // at its period, not when it was posted
    CHECK(rispa::daemon::started_program_period(rig.status().started_program.get()) == now + 200);
    CHECK(rig.loop().state() == State::running);
    CHECK(rig.loop().last_record().phase == index);
    CHECK(rig.loop().last_record().valve_enable == (index != 3));  // rest: vented while running
    if (index == 3) rig.mailbox().post_marker(*slot);
    for (int i = 0; i < 300; ++i) counted_step();
    CHECK(rig.loop().last_record().valve_enable == (index != 3));
    rig.mailbox().collect_retired();
  }
  CHECK(rig.loop().faults() == 0);
  CHECK(allocations == 0);
  telemetry.stop();
  summary.finish();
  const auto json = summary.to_json();
  REQUIRE(json["phases"].size() == 3);
  CHECK(json["phases"][1]["actuated_records"] == 0);  // the rest phase
  CHECK(json["phases"][2]["actuated_records"] ==
        100);  // the regulation ends at its time_s: the phase with it
  CHECK_THAT(rispa::testing::read_file(scratch.file("t.csv")), Catch::Contains(",3,meal\n"));
}

TEST_CASE("the control loop does not allocate with five subscribers streaming every period",
          "[daemon][alloc][subscribe]") {
  auto broadcast = std::make_unique<rispa::daemon::RecordBroadcast>();
  rispa::daemon::LoopServices services;
  services.broadcast = broadcast.get();
  rispa::testing::SimRig rig(R"({"type":"peristalsis","frequency_hz":0.5,"amplitude_mm":15})", services);
  REQUIRE(rig.step_until(State::running, 100) > 0);
  rispa::daemon::SubscriptionOptions options;
  options.hcs_count = rig.configuration().hcs_count();
  rispa::daemon::SubscriptionServer server(
      *broadcast,
      [] {
        return nlohmann::json{{"state", "running"}};
      },
      options);
  std::vector<std::unique_ptr<rispa::testing::Subscriber>> subscribers;
  std::vector<std::thread> readers;
  std::array<std::atomic<int>, 5> samples{};
  std::atomic<bool> done{false};
  for (std::size_t i = 0; i < 5; ++i) {
    subscribers.push_back(std::make_unique<rispa::testing::Subscriber>());
    // The reader holds its own subscriber: the vector reallocates as the next ones are added.
    rispa::testing::Subscriber* const subscriber = subscribers.back().get();
    server.add(subscriber->give(), rispa::daemon::parse_subscription(
                                       nlohmann::json::parse(R"({"rate_hz":50,"status_hz":10})"), 50.0));
    readers.emplace_back([&, i, subscriber] {
      while (!done.load()) {
        const auto line = subscriber->next(std::chrono::milliseconds(100));
        if (line && (*line)["type"] == "sample") ++samples[i];
      }
    });
  }
  // At least 3000 periods, and on until every subscriber has had 500 samples (a sanitized build on a
  // loaded machine streams slower than the loop steps), within 60000.
  const auto streamed = [&samples] {
    return std::all_of(samples.begin(), samples.end(),
                       [](const std::atomic<int>& n) { return n.load() > 500; });
  };
  uint64_t allocations = 0;
  for (int period = 0; period < 60000 && (period < 3000 || !streamed()); ++period) {
    {
      const rispa::testing::AllocationCounter counter;
      rig.step();
      allocations += counter.allocations();
    }
    if (period % 10 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));  // let them stream
  }
  done.store(true);
  for (auto& reader : readers) reader.join();
  CHECK(server.subscribers() == 5);
  for (const std::atomic<int>& count : samples) CHECK(count.load() > 500);  // they were streaming meanwhile
  CHECK(allocations == 0);
}

TEST_CASE("an identify program excites one HCS, records every period and ends vented, without allocating",
          "[daemon][alloc][identify]") {
  rispa::daemon::IdentificationSampler sampler(6000);
  rispa::daemon::LoopServices services;
  services.identification_sampler = &sampler;
  sampler.open();  // as the identify command does before it arms
  rispa::testing::SimRig rig(R"({"type":"identify","hcs":2})", services);
  REQUIRE(rig.step_until(State::running, 100) > 0);
  uint64_t allocations = 0;
  {
    const rispa::testing::AllocationCounter counter;
    rig.step(5700);  // the excitation's 111 s at 50 Hz, then its end
    allocations = counter.allocations();
  }
  CHECK(allocations == 0);
  CHECK(rig.loop().state() == State::idle);
  const std::size_t collected = sampler.collected();
  CHECK(collected >= 5549);
  CHECK(collected <= 5551);
  double peak_kpa = 0.0;
  for (std::size_t k = 0; k < collected; ++k) {
    CHECK(sampler.sample(k).phase == 2);
    peak_kpa = std::max(peak_kpa, sampler.sample(k).command_kpa);
  }
  const auto& limits = rig.configuration().daemon.limits;
  CHECK(peak_kpa > 1.0);
  CHECK(peak_kpa <= limits.p_max_kpa[1] + 1e-9);
  CHECK(rig.devices_line().rfind("enable=0", 0) == 0);  // vented at the end
}
