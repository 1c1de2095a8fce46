// The soak in CI: three simulated hours of config/protocols/soak_hour.toml (its text three times: twelve
// phases) through rispad in virtual time with telemetry decimated (every = 50). Resident memory, sampled
// against the simulated time, follows the plan of the phase running (and of the next, built ahead), so hours
// are compared at their peaks: the third hour's stays within 1 MiB of the second's, the first whose plans are
// all built by the runner thread (the first phase's is built before the start). The hours track alike (RMSE
// from the per-phase summary, which sums every period). scripts/bench runs the same for 24 h and reports the
// figures.

#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "process.hpp"

namespace {

using rispa::testing::ScratchDir;

long status_kib(pid_t pid, const std::string& field) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  while (status >> key) {
    if (key == field) {
      long value = -1;
      status >> value;
      return value;
    }
    status.ignore(4096, '\n');
  }
  return -1;
}

// t of the last whole row of a telemetry file being written (-1 before the first row).
double last_row_t(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return -1.0;
  const std::streamoff size = in.tellg();
  const std::streamoff from = std::max<std::streamoff>(0, size - 4096);
  in.seekg(from);
  std::string tail(static_cast<std::size_t>(size - from), '\0');
  in.read(tail.data(), static_cast<std::streamsize>(tail.size()));
  const std::size_t end = tail.rfind('\n');
  if (end == std::string::npos || end == 0) return -1.0;
  const std::size_t begin = tail.rfind('\n', end - 1);
  const std::size_t start = begin == std::string::npos ? 0 : begin + 1;
  const std::string line = tail.substr(start, end - start);
  if (line.empty() || line[0] == '#' || line[0] == 't') return -1.0;
  return std::stod(line);
}

std::string write_text(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

}  // namespace

TEST_CASE("soak: 3 h of a four-phase protocol in virtual time, flat memory, the hours alike",
          "[daemon][telemetry][soak]") {
  ScratchDir scratch;
  const std::string hour =
      rispa::testing::read_file(std::string(RISPA_SOURCE_DIR) + "/config/protocols/soak_hour.toml");
  REQUIRE(!hour.empty());
  const std::string protocol = write_text(scratch.file("soak.toml"), hour + hour + hour);
  std::string config = rispa::testing::read_file(std::string(RISPA_SOURCE_DIR) + "/config/sim.toml");
  const std::size_t section = config.find("[telemetry]\n");
  REQUIRE(section != std::string::npos);
  config.insert(section + 12, "every = 50\n");
  const std::string csv = scratch.file("soak.csv");
  rispa::testing::Process rispad(
      {RISPAD_PATH, "--config", write_text(scratch.file("sim.toml"), config), "--virtual-time", "--duration",
       "10801", "--telemetry", csv, "--protocol", protocol, "--socket", scratch.file("rispad.sock")},
      scratch.file("rispad"));
  std::vector<long> hourly_peak_kib(3, -1);
  int code = -1;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(10);  // sanitizers: slow
  while (!rispad.try_wait(code)) {
    REQUIRE(std::chrono::steady_clock::now() < deadline);
    const long rss_kib = status_kib(rispad.pid(), "VmRSS:");
    const double t_s = last_row_t(csv);
    if (t_s >= 0.0 && t_s < 3 * 3600.0 && rss_kib > 0) {
      long& peak = hourly_peak_kib[static_cast<std::size_t>(t_s / 3600.0)];
      peak = std::max(peak, rss_kib);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  INFO(rispad.err());
  REQUIRE(code == 0);

  const auto summary = nlohmann::json::parse(rispa::testing::read_file(csv + ".summary.json"));
  REQUIRE(summary["phases"].size() == 12);
  std::vector<double> sq(3, 0.0), n(3, 0.0);
  for (const auto& phase : summary["phases"]) {
    const auto hour_index = static_cast<std::size_t>(phase["start_t_s"].get<double>() / 3600.0);
    REQUIRE(hour_index < 3);
    const double rmse = phase["rmse_mm"].get<double>();
    const auto records = phase["actuated_records"].get<double>();
    sq[hour_index] += rmse * rmse * records;
    n[hour_index] += records;
  }
  std::vector<double> rmse_mm;
  for (std::size_t h = 0; h < 3; ++h) rmse_mm.push_back(std::sqrt(sq[h] / n[h]));
  WARN("soak 3 h: RMSE per hour " << rmse_mm[0] << ", " << rmse_mm[1] << ", " << rmse_mm[2]
                                  << " mm; peak RSS per hour " << hourly_peak_kib[0] << ", "
                                  << hourly_peak_kib[1] << ", " << hourly_peak_kib[2] << " KiB");
  const auto [lowest, highest] = std::minmax_element(rmse_mm.begin(), rmse_mm.end());
  CHECK(*highest / *lowest - 1.0 < 0.05);
  CHECK(summary["run"]["faults"] == 0);
  for (const long peak : hourly_peak_kib) REQUIRE(peak > 0);
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  WARN(
      "RSS bounds not checked under a sanitizer (its shadow memory and quarantine say nothing of rispad's "
      "own)");
#else
  CHECK(hourly_peak_kib[2] - hourly_peak_kib[1] < 1024);
#if defined(RISPA_UNDER_EMULATION)
  WARN("absolute RSS bound not checked under user-mode emulation (the emulator's code cache is in the RSS)");
#else
  CHECK(hourly_peak_kib[2] < 40 * 1024);
#endif
#endif
}
