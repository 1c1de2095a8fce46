// The control issue's figures end to end: rispad in virtual time against the mock drivers
// (register-level VCNL4040s behind a TCA9548A, the CAN valve node, GPIO) and the simulated plant
// whose parameters are 10 % off the model (config/sim.toml [plant]). The telemetry CSV's true*
// columns are the plant's own state.

#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "process.hpp"
#include "sim_config.hpp"
#include "telemetry_csv.hpp"

namespace {

using rispa::testing::kHcs;
using rispa::testing::kSimConfig;

rispa::testing::TelemetryCsv run_program(const rispa::testing::ScratchDir& scratch,
                                         const std::string& program, double duration_s) {
  const std::string csv = scratch.file("telemetry.csv");
  std::string err;
  const int code = rispa::testing::run(
      {RISPAD_PATH, "--config", kSimConfig, "--virtual-time", "--duration", std::to_string(duration_s),
       "--telemetry", csv, "--program", program, "--socket", scratch.file("rispad.sock")},
      scratch.file("rispad"), nullptr, &err);
  INFO(err);
  REQUIRE(code == 0);
  return rispa::testing::TelemetryCsv(csv);
}

void check_peristalsis(double frequency_hz, double duration_s, double rmse_limit_mm) {
  rispa::testing::ScratchDir scratch;
  const std::string program =
      R"({"type":"peristalsis","frequency_hz":)" + std::to_string(frequency_hz) + R"(,"amplitude_mm":15})";
  const auto csv = run_program(scratch, program, duration_s);
  const auto rmse = rispa::testing::tracking_rmse(csv, kHcs, 1.0 / frequency_hz);
  for (std::size_t i = 0; i < kHcs; ++i) {
    INFO("f = " << frequency_hz << " Hz, HCS " << i + 1 << ": RMSE " << rmse[i] << " mm");
    CHECK(rmse[i] <= rmse_limit_mm);
  }
  WARN("peristalsis " << frequency_hz << " Hz RMSE after the first period (mm): " << rmse[0] << " " << rmse[1]
                      << " " << rmse[2] << " " << rmse[3] << " " << rmse[4]);
}

}  // namespace

TEST_CASE("end to end: regulation 0 -> 15 mm in 3 s", "[daemon][e2e]") {
  rispa::testing::ScratchDir scratch;
  const auto csv = run_program(scratch, R"({"type":"regulation","target_mm":[15],"time_s":3})", 5.0);
  // The row at program time T = 3 s and its neighbours (20 ms apart) for the velocity.
  std::size_t at = csv.size();
  for (std::size_t row = 1; row + 1 < csv.size(); ++row) {
    if (csv.text(row, "state") != "running" && csv.text(row, "state") != "hold") continue;
    if (std::abs(csv.number(row, "program_t") - 3.0) < 0.005) at = row;
  }
  REQUIRE(at < csv.size());
  for (std::size_t i = 1; i <= kHcs; ++i) {
    const std::string k = "true" + std::to_string(i);
    const double r_mm = csv.number(at, k);
    const double dt_s = csv.number(at + 1, "t") - csv.number(at - 1, "t");
    const double v_mm_s = (csv.number(at + 1, k) - csv.number(at - 1, k)) / dt_s;
    INFO("HCS " << i << ": r(T) = " << r_mm << " mm, r'(T) = " << v_mm_s << " mm/s");
    CHECK(std::abs(r_mm - 15.0) < 0.2);
    CHECK(std::abs(v_mm_s) < 1.0);
    if (i == 1) WARN("regulation HCS 1: r(T) = " << r_mm << " mm, r'(T) = " << v_mm_s << " mm/s");
  }
  // Every period of the run is in the CSV (virtual time never drops), the faults column stays empty.
  CHECK(csv.size() == 250);
  for (std::size_t row = 0; row < csv.size(); ++row) CHECK(csv.text(row, "faults").empty());
}

TEST_CASE("end to end: peristalsis at 0.5 Hz", "[daemon][e2e]") { check_peristalsis(0.5, 10.0, 1.5); }

TEST_CASE("end to end: peristalsis at 1 Hz", "[daemon][e2e]") { check_peristalsis(1.0, 10.0, 3.4); }

TEST_CASE("end to end: peristalsis at 0.05 Hz over two periods", "[daemon][e2e][slow]") {
  check_peristalsis(0.05, 40.5, 0.3);
}
