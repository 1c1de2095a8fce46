// Protocols through the rispad binary: a four-phase protocol in virtual time switches at the set times
// to within one period without a jump the plans do not ask for, and its per-phase summary matches the
// test's own recomputation from the CSV; pause, resume, skip, abort, mark and check over the socket
// (real time); broken protocol files refused with file, line and key before anything moves.

#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <csignal>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "process.hpp"
#include "rispa/daemon/program.hpp"
#include "rispa/daemon/protocol.hpp"
#include "rispa/daemon/telemetry_summary.hpp"
#include "rispactl_run.hpp"
#include "rispad_instance.hpp"
#include "sim_config.hpp"
#include "telemetry_csv.hpp"

using rispa::testing::Ctl;
using rispa::testing::rispactl;

using namespace std::chrono_literals;
using nlohmann::json;
using rispa::daemon::SummaryStats;
using rispa::testing::TelemetryCsv;

namespace {

using rispa::testing::kHcs;
constexpr double kPeriodS = 0.02;
constexpr double kPmaxKpa = 50.0;  // config/sim.toml [limits] p_max_kpa
const std::string kExample =
    std::string(RISPA_SOURCE_DIR) + "/config/protocols/healthy_then_pathological.toml";

std::string hcs(const char* prefix, std::size_t i) { return prefix + std::to_string(i + 1); }

// The first row of each phase (by the `phase` column, 1-based), in order.
std::map<int, std::size_t> first_rows(const TelemetryCsv& csv) {
  std::map<int, std::size_t> first;
  for (std::size_t row = 0; row < csv.size(); ++row) {
    const int phase = std::stoi(csv.text(row, "phase"));
    if (phase != 0 && first.count(phase) == 0) first[phase] = row;
  }
  return first;
}

// The largest step of `column` (any HCS) between consecutive rows of [from, to).
double largest_step(const TelemetryCsv& csv, const char* column, std::size_t from, std::size_t to) {
  double step = 0.0;
  for (std::size_t row = from + 1; row < to; ++row) {
    for (std::size_t i = 0; i < kHcs; ++i) {
      step = std::max(step, std::abs(csv.number(row, hcs(column, i)) - csv.number(row - 1, hcs(column, i))));
    }
  }
  return step;
}

double step_at(const TelemetryCsv& csv, const char* column, std::size_t row) {
  double step = 0.0;
  for (std::size_t i = 0; i < kHcs; ++i) {
    step = std::max(step, std::abs(csv.number(row, hcs(column, i)) - csv.number(row - 1, hcs(column, i))));
  }
  return step;
}

// The test's own summary of the rows of each `phase` value, computed from the CSV by the definitions in
// telemetry_summary.hpp (into its SummaryStats).
std::map<int, SummaryStats> recompute(const TelemetryCsv& csv) {
  std::map<int, SummaryStats> phases;
  std::string previous_faults;
  for (std::size_t row = 0; row < csv.size(); ++row) {
    SummaryStats& r = phases[std::stoi(csv.text(row, "phase"))];
    ++r.records;
    if (csv.text(row, "valve_enable") == "1") {
      ++r.actuated_records;
      for (std::size_t i = 0; i < kHcs; ++i) {
        const double e = csv.number(row, hcs("meas", i)) - csv.number(row, hcs("ref", i));
        r.error_sq_sum += e * e;
        r.max_abs_error_mm = std::max(r.max_abs_error_mm, std::abs(e));
      }
    }
    bool saturated = false;
    for (std::size_t i = 0; i < kHcs; ++i)
      saturated = saturated || csv.number(row, hcs("cmd", i)) >= kPmaxKpa;
    if (saturated) ++r.saturated_records;
    const std::string faults = csv.text(row, "faults");
    if (!faults.empty() && faults != previous_faults) ++r.faults;
    previous_faults = faults;
    if (csv.number(row, "latency_us") + csv.number(row, "exec_us") > kPeriodS * 1e6) ++r.overruns;
  }
  return phases;
}

}  // namespace

TEST_CASE("protocol: four phases switch at their set times, without a jump, summarised per phase",
          "[daemon][protocol][e2e]") {
  rispa::testing::ScratchDir scratch;
  const std::string telemetry = scratch.file("run.csv");
  std::string err;
  const int code =
      rispa::testing::run({RISPAD_PATH, "--config", std::string(RISPA_SOURCE_DIR) + "/config/sim.toml",
                           "--virtual-time", "--duration", "175", "--telemetry", telemetry, "--socket",
                           scratch.file("s.sock"), "--protocol", kExample},
                          scratch.file("rispad"), nullptr, &err);
  INFO(err);
  REQUIRE(code == 0);
  const TelemetryCsv csv(telemetry);
  const auto configuration =
      rispa::daemon::load_configuration(std::string(RISPA_SOURCE_DIR) + "/config/sim.toml");
  const auto protocol = rispa::daemon::load_protocol(kExample, configuration);
  const auto first = first_rows(csv);
  REQUIRE(first.size() == 4);
  const double durations_s[] = {60.0, 60.0, 20.0, 20.0};
  const double start_s = csv.number(first.at(1), "t");
  double planned_s = start_s;
  // Phase i's reference as the protocol defines it: its spec, started where phase i-1's reference ends.
  const rispa::daemon::ProgramBuilder builder(configuration);
  std::vector<std::unique_ptr<rispa::daemon::Program>> programs;
  const auto planned_reference = [&](int phase, std::vector<double>& start_mm) {
    programs.push_back(builder.build(protocol.phases[static_cast<std::size_t>(phase - 1)].spec, start_mm));
    std::vector<rispa::model::ReferenceSample> end(kHcs);
    programs.back()->reference->sample(durations_s[phase - 1], end);
    const rispa::model::Reference* reference = programs.back()->reference.get();
    for (std::size_t i = 0; i < kHcs; ++i) start_mm[i] = end[i].z_m * 1e3;
    return reference;
  };
  std::vector<double> previous_end_mm(kHcs, 0.0);
  for (int phase = 1; phase <= 4; ++phase) {
    INFO("phase " << phase);
    const std::size_t row = first.at(phase);
    if (phase == 1) (void)planned_reference(phase, previous_end_mm);
    // At the set time to within one period (virtual time: exactly).
    CHECK(std::abs(csv.number(row, "t") - planned_s) <= kPeriodS + 1e-6);
    CHECK(csv.text(row, "state") == "running");
    planned_s += durations_s[phase - 1];
    const std::size_t end = phase < 4 ? first.at(phase + 1) : csv.size();
    if (phase == 1) continue;
    if (phase == 4) {  // rest: vented from its first record on
      for (std::size_t r = row; r < end && std::stoi(csv.text(r, "phase")) == 4; ++r) {
        CHECK(csv.text(r, "valve_enable") == "0");
        for (std::size_t i = 0; i < kHcs; ++i) CHECK(csv.number(r, hcs("cmd", i)) == 0.0);
      }
      continue;
    }
    // No jump but what the new plan asks for: the reference at the switch is the new phase's own reference
    // at its start (built here from the phase's spec, starting where the previous reference ended), and
    // the estimator carries over: neither it nor the ring (the plant's true position) moves more at the
    // switch than from one period to the next within the phase before.
    const rispa::daemon::ProgramSpec& spec = protocol.phases[static_cast<std::size_t>(phase - 1)].spec;
    std::vector<rispa::model::ReferenceSample> planned(kHcs);
    planned_reference(phase, previous_end_mm)->sample(csv.number(row, "program_t"), planned);
    // (ref_requested: the program's reference; ref is what the controller tracks, a regulation's target.)
    for (std::size_t i = 0; i < kHcs; ++i) {
      CHECK(csv.number(row, hcs("ref_requested", i)) == Approx(planned[i].z_m * 1e3).margin(1e-4));
    }
    CHECK(step_at(csv, "true", row) <= largest_step(csv, "true", first.at(phase - 1), row) + 1e-4);
    CHECK(step_at(csv, "est", row) <= largest_step(csv, "est", first.at(phase - 1), row) + 1e-4);
    if (spec.kind == rispa::daemon::ProgramKind::regulation) {  // starts where the previous phase ended
      CHECK(step_at(csv, "ref_requested", row) <= largest_step(csv, "ref_requested", row, end) + 1e-4);
    }
  }
  // Phase 4 ends at its set time too: the protocol's end (a rest at the end ends in idle).
  const std::size_t after = first.at(4) + static_cast<std::size_t>(std::llround(20.0 / kPeriodS));
  REQUIRE(after < csv.size());
  CHECK(csv.text(after, "phase") == "0");
  CHECK(csv.text(after, "state") == "idle");
  CHECK(csv.text(after - 1, "phase") == "4");

  // The summary beside the telemetry, against the test's own computation from the CSV.
  std::ifstream in(telemetry + ".summary.json");
  REQUIRE(in);
  const json summary = json::parse(in);
  CHECK(summary["complete"] == true);
  const auto recomputed = recompute(csv);
  REQUIRE(summary["phases"].size() == 4);
  const char* names[] = {"healthy", "pathological", "contraction", "rest"};
  for (const json& phase : summary["phases"]) {
    const int index = phase["phase"].get<int>();
    INFO("phase " << index);
    const SummaryStats& r = recomputed.at(index);
    CHECK(phase["name"] == names[index - 1]);
    CHECK(phase["records"].get<uint64_t>() == r.records);
    CHECK(phase["actuated_records"].get<uint64_t>() == r.actuated_records);
    CHECK(phase["saturated_s"].get<double>() == Approx(static_cast<double>(r.saturated_records) * kPeriodS));
    CHECK(phase["faults"].get<uint64_t>() == r.faults);
    CHECK(phase["overruns"].get<uint64_t>() == r.overruns);
    if (r.actuated_records == 0) {
      CHECK(phase["rmse_mm"].is_null());
      continue;
    }
    // The CSV rounds positions to 10 nm.
    CHECK(phase["rmse_mm"].get<double>() ==
          Approx(std::sqrt(r.error_sq_sum / static_cast<double>(r.actuated_records * kHcs))).margin(1e-4));
    CHECK(phase["max_abs_error_mm"].get<double>() == Approx(r.max_abs_error_mm).margin(1e-4));
  }
  CHECK(summary["run"]["records"].get<uint64_t>() == csv.size());
  CHECK_THAT(err, Catch::Contains("summary: phase 2 'pathological'"));
  CHECK_THAT(err, Catch::Contains("summary: run:"));
}

TEST_CASE("protocol: start, mark, pause, resume, skip, abort and check over the socket",
          "[daemon][protocol][socket]") {
  rispa::testing::ScratchDir scratch;
  const std::string protocol = scratch.write(
      "three.toml",
      "[[phase]]\nname = \"waves\"\ntype = \"peristalsis\"\nfrequency_hz = 0.1\namplitude_mm = 8\n"
      "duration_s = 30\n\n[[phase]]\nname = \"squeeze\"\ntype = \"regulation\"\ntarget_mm = [6]\n"
      "time_s = 2\nduration_s = 30\n\n[[phase]]\nname = \"still\"\ntype = \"hold\"\nduration_s = 30\n");
  const std::string broken =
      scratch.write("broken.toml", "[[phase]]\nname = \"x\"\ntype = \"rest\"\nduration_s = 0\n");
  const std::string telemetry = scratch.file("rt.csv");
  rispa::testing::RispadInstance rispad(scratch, "proto", {"--telemetry", telemetry});
  REQUIRE(rispad.wait_state("running")["state"] == "running");
  const std::string& socket = rispad.socket();
  const std::string out = scratch.file("ctl.out");

  Ctl ctl = rispactl(socket, "protocol check " + broken, out);
  CHECK(ctl.code == 1);
  CHECK_THAT(ctl.out, Catch::Contains(broken + ":4: key 'phase[1].duration_s': must be positive"));
  ctl = rispactl(socket, "protocol check " + protocol, out);
  CHECK(ctl.code == 0);
  CHECK_THAT(ctl.out, Catch::Contains("\"squeeze\""));
  CHECK(rispactl(socket, "protocol pause", out).code == 1);  // nothing runs yet

  ctl = rispactl(socket, "protocol start " + protocol, out);
  INFO(ctl.out);
  REQUIRE(ctl.code == 0);
  json status =
      rispad.wait_status([](const json& s) { return s["protocol"].value("stage", "") == "running"; });
  CHECK(status["protocol"]["phase"]["index"] == 1);
  CHECK(status["protocol"]["phase"]["name"] == "waves");
  CHECK(status["protocol"]["phase_count"] == 3);
  CHECK(status["protocol"]["duration_s"] == 90.0);
  // While it runs, programs and streams are the protocol's.
  CHECK(rispad.request({{"cmd", "program"}, {"type", "preset"}, {"name", "normal"}})["ok"] == false);
  CHECK(rispad.request({{"cmd", "stream"}, {"z_mm", {1}}})["ok"] == false);

  ctl = rispactl(socket, "mark 'meal added, 250 ml'", out);
  CHECK(ctl.code == 0);
  CHECK_THAT(ctl.out, Catch::Contains("meal added  250 ml"));
  CHECK(rispactl(socket, "mark ''", out).code == 1);

  std::this_thread::sleep_for(500ms);
  ctl = rispactl(socket, "protocol pause", out);
  CHECK(ctl.code == 0);
  status = rispad.wait_state("hold");
  CHECK(status["protocol"]["paused"] == true);
  const double paused_at_s = status["protocol"]["phase_elapsed_s"].get<double>();
  CHECK(paused_at_s > 0.3);
  std::this_thread::sleep_for(600ms);
  status = rispad.request({{"cmd", "status"}});
  CHECK(status["state"] == "hold");
  CHECK(status["protocol"]["phase_elapsed_s"].get<double>() == paused_at_s);  // the phase's clock stopped
  CHECK(rispad.request({{"cmd", "arm"}})["ok"] == false);  // resume, not arm, continues a paused protocol

  CHECK(rispactl(socket, "protocol resume", out).code == 0);
  status = rispad.wait_state("running");
  CHECK(status["protocol"]["paused"] == false);
  std::this_thread::sleep_for(300ms);
  status = rispad.request({{"cmd", "status"}});
  const double resumed_s = status["protocol"]["phase_elapsed_s"].get<double>();
  CHECK(resumed_s > paused_at_s);        // continues where it paused ...
  CHECK(resumed_s < paused_at_s + 1.0);  // ... not where it would have been without the pause
  CHECK(status["protocol"]["phase"]["index"] == 1);

  CHECK(rispactl(socket, "protocol skip", out).code == 0);
  status = rispad.wait_status([](const json& s) { return s["protocol"]["phase"]["index"] == 2; });
  CHECK(status["protocol"]["phase"]["name"] == "squeeze");
  std::this_thread::sleep_for(500ms);

  CHECK(rispactl(socket, "protocol abort", out).code == 0);
  status = rispad.wait_state("hold");  // [program] on_end = "hold" in sim.toml
  CHECK(status["protocol"]["stage"] == "ended");
  CHECK(rispactl(socket, "protocol skip", out).code == 1);
  CHECK(rispad.request({{"cmd", "program"}, {"type", "preset"}, {"name", "normal"}})["ok"] ==
        true);  // free again

  rispad.process().signal(SIGTERM);
  CHECK(rispad.process().wait_for(10s) == 0);
  const TelemetryCsv csv(telemetry);
  std::size_t marked = 0;
  std::map<std::string, std::size_t> phases;
  for (std::size_t row = 0; row < csv.size(); ++row) {
    if (!csv.text(row, "marker").empty()) {
      ++marked;
      CHECK(csv.text(row, "marker") == "meal added  250 ml");
    }
    ++phases[csv.text(row, "phase")];
  }
  CHECK(marked == 1);
  CHECK(phases.count("1") == 1);
  CHECK(phases.count("2") == 1);
  CHECK(phases.count("3") == 0);  // skipped into 2, aborted there
}

TEST_CASE("protocol: a broken file is refused before anything moves", "[daemon][protocol][e2e]") {
  rispa::testing::ScratchDir scratch;
  const std::string broken = scratch.write(
      "broken.toml", "[[phase]]\nname = \"x\"\ntype = \"preset\"\npreset = \"hiccup\"\nduration_s = 5\n");
  std::string err;
  const std::string config = std::string(RISPA_SOURCE_DIR) + "/config/sim.toml";
  CHECK(rispa::testing::run(
            {RISPAD_PATH, "--config", config, "--virtual-time", "--duration", "5", "--telemetry",
             scratch.file("t.csv"), "--socket", scratch.file("s.sock"), "--protocol", broken},
            scratch.file("run"), nullptr, &err) == 2);
  CHECK_THAT(err, Catch::Contains(broken + ":4: key 'phase[1].preset'"));
  CHECK_FALSE(std::ifstream(scratch.file("t.csv")));  // never started

  // [protocol] file in the configuration, checked by --check-config (relative to the configuration).
  const std::string with_protocol = scratch.file("with_protocol.toml");
  std::ofstream(with_protocol) << rispa::testing::read_file(config)
                               << "\n[protocol]\nfile = \"broken.toml\"\n";
  std::string out;
  CHECK(rispa::testing::run({RISPAD_PATH, "--check-config", with_protocol}, scratch.file("check"), &out,
                            &err) == 2);
  CHECK_THAT(err, Catch::Contains(broken + ":4: key 'phase[1].preset'"));
  std::ofstream(broken) << "[[phase]]\nname = \"x\"\ntype = \"rest\"\nduration_s = 5\n";
  CHECK(rispa::testing::run({RISPAD_PATH, "--check-config", with_protocol}, scratch.file("check"), &out,
                            &err) == 0);
  CHECK_THAT(out, Catch::Contains("protocol " + broken + ": 1 phases, 5 s"));
  CHECK(rispa::testing::run({RISPAD_PATH, "--check-config", config, "--protocol", kExample},
                            scratch.file("check"), &out, &err) == 0);
  CHECK_THAT(out, Catch::Contains("4 phases, 160 s"));
}

TEST_CASE("protocol: repeat, until = \"end\", rest and from_rest keep the schedule",
          "[daemon][protocol][e2e]") {
  rispa::testing::ScratchDir scratch;
  const std::string protocol = scratch.write("repeat.toml", R"(
[[phase]]
name = "waves"
type = "peristalsis"
frequency_hz = 0.2
amplitude_mm = 8
duration_s = 5
repeat = 2

[[phase]]
name = "squeeze"
type = "regulation"
target_mm = [6]
time_s = 2
shape = "paced"
until = "end"
repeat = 2

[[phase]]
name = "rest"
type = "rest"
duration_s = 3

[[phase]]
name = "again"
type = "regulation"
target_mm = [4]
time_s = 2
shape = "paced"
duration_s = 4
from_rest = true
)");
  const std::string telemetry = scratch.file("run.csv");
  std::string err;
  REQUIRE(rispa::testing::run({RISPAD_PATH, "--config", std::string(RISPA_SOURCE_DIR) + "/config/sim.toml",
                               "--virtual-time", "--duration", "30", "--telemetry", telemetry, "--socket",
                               scratch.file("s.sock"), "--protocol", protocol},
                              scratch.file("rispad"), nullptr, &err) == 0);
  INFO(err);
  const TelemetryCsv csv(telemetry);
  const auto first = first_rows(csv);
  REQUIRE(first.size() == 4);
  const std::size_t start = first.at(1);
  const auto row_at = [&](double offset_s) {
    return start + static_cast<std::size_t>(std::llround(offset_s / kPeriodS));
  };
  CHECK(first.at(2) == row_at(10.0));  // 2 x 5 s
  CHECK(first.at(3) == row_at(14.0));  // 2 x the regulation's own 2 s
  CHECK(first.at(4) == row_at(17.0));
  // Each repetition runs its program from t = 0.
  CHECK(csv.number(row_at(5.0), "program_t") == 0.0);
  CHECK(csv.number(row_at(5.0) - 1, "program_t") == Approx(5.0 - kPeriodS));
  CHECK(csv.number(row_at(12.0), "program_t") == 0.0);
  CHECK(csv.text(row_at(5.0), "phase") == "1");
  // The squeeze starts where the waves' reference ended (2 full periods: back at the wave's start) and gets
  // there.
  CHECK(csv.number(row_at(14.0) - 1, "ref1") == Approx(6.0).margin(1e-4));
  // Rest: vented; the phase after it starts from rest and actuates again.
  CHECK(csv.text(row_at(15.0), "valve_enable") == "0");
  CHECK(csv.text(first.at(4), "valve_enable") == "1");
  CHECK(csv.number(first.at(4), "ref1") == Approx(0.0).margin(1e-3));
  CHECK(csv.number(row_at(21.0) - 1, "ref1") == Approx(4.0).margin(1e-3));
  // The protocol ends at 21 s: hold ([program] on_end), no phase.
  CHECK(csv.text(row_at(21.0), "phase") == "0");
  CHECK(csv.text(row_at(22.0), "state") == "hold");
}

TEST_CASE("protocol: pause and skip before the first phase has begun say why, and work once it runs",
          "[daemon][protocol][socket]") {
  rispa::testing::ScratchDir scratch;
  // config/sim.toml without arm_at_start: the protocol loaded at start waits for `arm`.
  std::ifstream in(std::string(RISPA_SOURCE_DIR) + "/config/sim.toml");
  std::string config((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t at = config.find("arm_at_start = true");
  REQUIRE(at != std::string::npos);
  config.replace(at, std::string("arm_at_start = true").size(), "arm_at_start = false");
  std::ofstream(scratch.file("waits.toml")) << config;
  rispa::testing::RispadInstance rispad(scratch, "waits", {"--protocol", kExample}, {},
                                        scratch.file("waits.toml"));
  const json idle = rispad.wait_status([](const json& s) {
    return s.value("state", "") == "idle" && s["protocol"].value("stage", "") == "waiting_for_arm";
  });
  REQUIRE(idle["protocol"].value("stage", "") == "waiting_for_arm");
  const std::string out = scratch.file("ctl.out");
  for (const char* command : {"protocol pause", "protocol skip"}) {
    INFO(command);
    const Ctl ctl = rispactl(rispad.socket(), command, out);
    CHECK(ctl.code == 1);
    CHECK_THAT(ctl.out, Catch::Contains("the protocol waits for arm: its first phase has not begun"));
  }
  REQUIRE(rispactl(rispad.socket(), "arm", out).code == 0);
  const json running =
      rispad.wait_status([](const json& s) { return s["protocol"].value("stage", "") == "running"; });
  REQUIRE(running["protocol"].value("stage", "") == "running");
  const Ctl paused = rispactl(rispad.socket(), "protocol pause", out);
  INFO(paused.out);
  CHECK(paused.code == 0);
  CHECK(rispactl(rispad.socket(), "protocol abort", out).code == 0);
}
