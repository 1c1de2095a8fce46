// A trajectory longer than the old 1800 s plan cap, through rispad in virtual time: it tracks after 1800 s as
// before (the plan is built ahead in chunks; it used to freeze there), in bounded memory (the file is
// streamed).
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "process.hpp"
#include "sim_config.hpp"

namespace {

using rispa::testing::kHcs;
constexpr double kHcsD = 5.0;

// 40 min at 50 Hz of a wave that never repeats (incommensurate sines, 2..14 mm):
// scripts/make_trajectory.py's.
void write_wave(const std::string& path, double duration_s) {
  std::ofstream out(path);
  out << "t,z1,z2,z3,z4,z5\n";
  const double f[3] = {std::sqrt(2.0) / 255.0, std::sqrt(3.0) / 34.6, std::sqrt(5.0) / 8.94};
  const double w[3] = {0.45, 0.4, 0.15};
  char line[128];
  for (long k = 0; k <= std::lround(duration_s * 50.0); ++k) {
    const double t = static_cast<double>(k) / 50.0;
    double z[kHcs];
    for (std::size_t i = 0; i < kHcs; ++i) {
      const double phase = 2.0 * M_PI * static_cast<double>(i) / kHcsD;
      double wave = 0.0;
      for (int j = 0; j < 3; ++j) wave += w[j] * std::sin(2.0 * M_PI * f[j] * t + (j + 1.0) * phase);
      z[i] = 8.0 + 6.0 * wave;
    }
    std::snprintf(line, sizeof line, "%.2f,%.3f,%.3f,%.3f,%.3f,%.3f\n", t, z[0], z[1], z[2], z[3], z[4]);
    out << line;
  }
}

long vm_hwm_kib(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  long value = -1;
  while (status >> key) {
    if (key == "VmHWM:") {
      status >> value;
      return value;
    }
    status.ignore(4096, '\n');
  }
  return -1;
}

// Tracking RMSE (true - ref, every HCS) of the running rows with program_t in [from, to), read line by line.
struct Windows {
  double before_sq = 0.0, after_sq = 0.0;
  long before_n = 0, after_n = 0;
  double last_running_t = 0.0;
};

Windows tracking(const std::string& csv_path, double split_s) {
  std::ifstream in(csv_path);
  std::string line;
  while (std::getline(in, line) && line.rfind('#', 0) == 0) {
  }  // the self-describing header's comment lines
  std::vector<std::string> header;
  {
    std::stringstream fields(line);
    for (std::string f; std::getline(fields, f, ',');) header.push_back(f);
  }
  const auto column = [&](const std::string& name) {
    for (std::size_t c = 0; c < header.size(); ++c) {
      if (header[c] == name) return c;
    }
    FAIL("no column " << name);
    return std::size_t{0};
  };
  const std::size_t state = column("state"), program_t = column("program_t"), ref1 = column("ref1"),
                    true1 = column("true1");
  Windows w;
  std::vector<std::string> f;
  while (std::getline(in, line)) {
    f.clear();
    std::stringstream fields(line);
    for (std::string v; std::getline(fields, v, ',');) f.push_back(v);
    if (!line.empty() && line.back() == ',') f.emplace_back();  // an empty last column (marker)
    if (f.size() < header.size() || f[state] != "running") continue;
    const double t = std::stod(f[program_t]);
    w.last_running_t = t;
    if (t < 300.0) continue;  // the start from rest to the wave
    double sq = 0.0;
    for (std::size_t i = 0; i < kHcs; ++i)
      sq += std::pow(std::stod(f[true1 + i]) - std::stod(f[ref1 + i]), 2);
    (t < split_s ? w.before_sq : w.after_sq) += sq;
    ++(t < split_s ? w.before_n : w.after_n);
  }
  return w;
}

}  // namespace

TEST_CASE("end to end: a 40 min trajectory tracks past 1800 s in bounded memory", "[daemon][e2e][long]") {
  const rispa::testing::ScratchDir scratch;
  const std::string trajectory = scratch.file("wave.csv");
  write_wave(trajectory, 2400.0);
  const std::string csv = scratch.file("telemetry.csv");
  rispa::testing::Process rispad(
      {RISPAD_PATH, "--config", std::string(RISPA_SOURCE_DIR) + "/config/sim.toml", "--virtual-time",
       "--duration", "2420", "--telemetry", csv, "--program",
       R"({"type":"trajectory","file":")" + trajectory + "\"}", "--socket", scratch.file("rispad.sock")},
      scratch.file("rispad"));
  long peak_kib = -1;
  int code = -1;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(3);
  while (!rispad.try_wait(code)) {
    peak_kib = std::max(peak_kib, vm_hwm_kib(rispad.pid()));
    REQUIRE(std::chrono::steady_clock::now() < deadline);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  INFO(rispad.err());
  REQUIRE(code == 0);
  const Windows w = tracking(csv, 1800.0);
  REQUIRE(w.before_n > 0);
  REQUIRE(w.after_n > 0);
  const double before_mm = std::sqrt(w.before_sq / (static_cast<double>(w.before_n) * kHcsD));
  const double after_mm = std::sqrt(w.after_sq / (static_cast<double>(w.after_n) * kHcsD));
  WARN("40 min trajectory: RMSE " << before_mm << " mm in [300, 1800) s, " << after_mm
                                  << " mm in [1800, 2400) s; "
                                  << "peak RSS " << static_cast<double>(peak_kib) / 1024.0 << " MB");
  CHECK(w.last_running_t > 2399.0);  // tracked to the end of the file, then held
  CHECK(after_mm < 1.1 * before_mm);
  CHECK(after_mm < 0.02);
  CHECK(peak_kib > 0);
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  // A sanitizer's shadow memory and quarantine (77 MB measured under ASan) say nothing of rispad's own size:
  // the bound is checked in the normal configuration only.
  WARN("peak RSS bound not checked under a sanitizer");
#elif defined(RISPA_UNDER_EMULATION)
  WARN("peak RSS bound not checked under user-mode emulation (the emulator's code cache is in the RSS)");
#else
  CHECK(peak_kib < 40 * 1024);
#endif
  // Nothing latched on the way (the builder never fell behind, the file never changed).
  CHECK(rispad.err().find(": fault ") == std::string::npos);
}
