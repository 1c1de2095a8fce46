// rispad --set SECTION.KEY=VALUE: one configuration value overridden on the command line and read by the
// file's own parser (an error names the --set and the key), and what it is for: config/fh_vs_sdre.toml run
// with both laws.

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "process.hpp"
#include "telemetry_csv.hpp"

namespace {

const std::string kSim = std::string(RISPA_SOURCE_DIR) + "/config/sim.toml";
const std::string kFhVsSdre = std::string(RISPA_SOURCE_DIR) + "/config/fh_vs_sdre.toml";
constexpr double kPeriodS = 0.02;

// The worst HCS's program time from which |true - target| stays within band_mm to the end (inf: never).
double time_within(const rispa::testing::TelemetryCsv& csv, double target_mm, double band_mm) {
  double worst = 0.0;
  for (std::size_t i = 1; i <= 5; ++i) {
    double last_outside = -1.0, last_t = -1.0;
    for (std::size_t row = 0; row < csv.size(); ++row) {
      if (csv.text(row, "state") != "running" && csv.text(row, "state") != "hold") continue;
      last_t = csv.number(row, "program_t");
      if (std::abs(csv.number(row, "true" + std::to_string(i)) - target_mm) > band_mm) last_outside = last_t;
    }
    if (last_t < 0.0 || last_outside >= last_t) return std::numeric_limits<double>::infinity();
    worst = std::max(worst, last_outside < 0.0 ? 0.0 : last_outside + kPeriodS);  // the first row inside
  }
  return worst;
}

}  // namespace

TEST_CASE("rispad --set overrides a configuration value; a bad one names the --set and the key",
          "[daemon][config][e2e]") {
  rispa::testing::ScratchDir scratch;
  std::string out, err;
  CHECK(rispa::testing::run({RISPAD_PATH, "--check-config", kSim, "--set", "controller.mode=sdre", "--set",
                             "controller.r=0.1"},
                            scratch.file("ok"), &out, &err) == 0);
  INFO(err);
  struct Bad {
    std::vector<std::string> sets;
    const char* expected;
  };
  const Bad kBad[] = {
      {{"controller.mode=sdrx"}, "--set:1: key 'controller.mode': 'sdrx' is not one of"},
      {{"controller.mode=sdre", "controller.r=-1"}, "--set:2: key 'controller.r': "},
      {{"controller.r=abc"}, "--set:1: key 'controller.r': expected a number"},
      {{"controller.nope=1"}, "--set:1: key 'controller.nope': unknown key"},
      {{"controler.mode=sdre"}, "--set:1: key 'controler': unknown key"},
      {{"sensor.bus=2"}, "--set:1: key 'sensor.bus': 'sensor' is not a table"},
      {{"controller.mode"}, "--set:1: expected section.key=value"},
      {{"controller..mode=sdre"}, "--set:1: key 'controller..mode': expected a dotted key"},
  };
  for (const Bad& bad : kBad) {
    std::vector<std::string> args{RISPAD_PATH, "--check-config", kSim};
    for (const std::string& s : bad.sets) args.insert(args.end(), {"--set", s});
    std::string bad_err;
    const int code = rispa::testing::run(args, scratch.file("bad"), nullptr, &bad_err);
    INFO(bad.sets.back() << " -> " << bad_err);
    CHECK(code == 2);
    CHECK(bad_err.find(bad.expected) != std::string::npos);
    CHECK(bad_err.size() < 300);
  }
}

TEST_CASE("config/fh_vs_sdre.toml: the FH law within 0.3 mm of 15 mm in <= 0.6 x the conventional law's time",
          "[daemon][config][e2e]") {
  rispa::testing::ScratchDir scratch;
  double within[2] = {0.0, 0.0};
  double final_offset_mm[2] = {0.0, 0.0};
  for (int law = 0; law < 2; ++law) {
    const std::string telemetry = scratch.file("t" + std::to_string(law) + ".csv");
    std::vector<std::string> args{
        RISPAD_PATH, "--config",    kFhVsSdre, "--virtual-time", "--duration",
        "4.2",       "--telemetry", telemetry, "--socket",       scratch.file("s.sock")};
    if (law == 1) args.insert(args.end(), {"--set", "controller.mode=sdre"});
    std::string err;
    const int code = rispa::testing::run(args, scratch.file("run"), nullptr, &err);
    INFO(err);
    REQUIRE(code == 0);
    const rispa::testing::TelemetryCsv csv(telemetry);
    within[law] = time_within(csv, 15.0, 0.3);
    for (std::size_t i = 1; i <= 5; ++i) {
      final_offset_mm[law] = std::max(
          final_offset_mm[law], std::abs(csv.number(csv.size() - 1, "true" + std::to_string(i)) - 15.0));
    }
  }
  INFO("within 0.3 mm: FH " << within[0] << " s, SDRE " << within[1] << " s; final offsets "
                            << final_offset_mm[0] << " / " << final_offset_mm[1] << " mm");
  CHECK(within[0] <= 0.6 * within[1]);
  CHECK(final_offset_mm[0] < 0.05);
  CHECK(final_offset_mm[1] < 0.05);
}
