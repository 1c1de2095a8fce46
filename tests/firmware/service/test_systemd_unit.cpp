// config/rispad.service: systemd-analyze verify must pass and the offline security exposure must
// stay <= 3.0, without hardening away what the daemon needs (real time, I2C/GPIO, CAN). The same for
// config/rispa-web.service, which must stay unprivileged, non-real-time and on loopback.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "../../support/skip.hpp"
#include "test_helpers.hpp"

namespace {

struct Output {
  int exit_code = -1;
  std::string text;  // stdout and stderr
};

Output run_shell(const std::string& command) {
  Output out;
  std::FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  REQUIRE(pipe != nullptr);
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0;) out.text.append(buffer, n);
  const int status = ::pclose(pipe);
  out.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

// The value of `key=` in the unit ("" when absent).
std::string unit_value(const std::string& key) {
  for (const auto& line : rispa::testing::read_lines(RISPAD_UNIT_PATH)) {
    if (line.rfind(key + "=", 0) == 0) return line.substr(key.size() + 1);
  }
  return "";
}

// systemd's byte sizes: a number with an optional K, M, G or T suffix (powers of 1024); -1 when not one.
double mebibytes(const std::string& size) {
  std::size_t used = 0;
  double value = -1;
  try {
    value = std::stod(size, &used);
  } catch (const std::exception&) {
    return -1;
  }
  const std::string suffix = size.substr(used);
  if (suffix == "K") return value / 1024;
  if (suffix == "M") return value;
  if (suffix == "G") return value * 1024;
  if (suffix == "T") return value * 1024 * 1024;
  return suffix.empty() ? value / (1024 * 1024) : -1;
}

void require_systemd_analyze() {
  if (std::system("command -v systemd-analyze > /dev/null 2>&1") != 0) {
    rispa::testing::skip_test("systemd-analyze is not installed (package systemd)");
  }
}

// verify checks that ExecStart's binary exists; /usr/bin/rispad is not installed on a build machine, so a
// copy with ExecStart=/bin/true (same arguments) is verified instead. No warnings about the unit either.
void check_verifies(const std::string& unit_path, const std::string& name, const std::string& binary) {
  require_systemd_analyze();
  rispa::testing::ScratchDir dir;
  std::string rewritten = rispa::testing::read_file(unit_path);
  const std::string exec_start = "\nExecStart=" + binary + " ";
  const auto at = rewritten.find(exec_start);
  REQUIRE(at != std::string::npos);
  rewritten.replace(at, exec_start.size(), "\nExecStart=/bin/true ");
  const std::string copy = dir.file(name);
  std::ofstream(copy) << rewritten;
  const Output out = run_shell("systemd-analyze verify " + copy);
  INFO(out.text);
  CHECK(out.exit_code == 0);
  CHECK(out.text.find(name + ":") == std::string::npos);
}

double exposure_of(const std::string& unit_path, const std::string& name) {
  require_systemd_analyze();
  const Output out = run_shell("systemd-analyze security --offline=true " + unit_path);
  const std::string overall = "Overall exposure level for " + name + ": ";
  INFO(out.text);
  const auto at = out.text.find(overall);
  REQUIRE(at != std::string::npos);
  const double exposure = std::stod(out.text.substr(at + overall.size()));
  std::printf("%s exposure: %.1f (systemd-analyze security --offline=true)\n", name.c_str(), exposure);
  return exposure;
}

}  // namespace

TEST_CASE("rispad.service passes systemd-analyze verify") {
  check_verifies(RISPAD_UNIT_PATH, "rispad.service", "/usr/bin/rispad");
}

TEST_CASE("rispad.service security exposure is at most 3.0") {
  CHECK(exposure_of(RISPAD_UNIT_PATH, "rispad.service") <= 3.0);
}

TEST_CASE("rispad.service keeps real time, devices and CAN") {
  const std::string unit = rispa::testing::read_file(RISPAD_UNIT_PATH);
  const auto lines = rispa::testing::read_lines(RISPAD_UNIT_PATH);
  const auto has = [&](const std::string& line) {
    return std::find(lines.begin(), lines.end(), line) != lines.end();
  };
  CHECK(has("Type=notify"));
  CHECK(has("WatchdogSec=2"));
  CHECK(has("LimitRTPRIO=90"));
  CHECK(has("LimitMEMLOCK=infinity"));
  CHECK(has("RestrictRealtime=no"));
  CHECK(has("DeviceAllow=char-i2c rw"));
  CHECK(has("DeviceAllow=char-gpiochip rw"));
  CHECK(has("RestrictAddressFamilies=AF_UNIX AF_CAN AF_NETLINK"));
  CHECK(has("RuntimeDirectory=rispa"));
  CHECK_FALSE(has("PrivateDevices=yes"));                // would hide /dev/i2c-* and /dev/gpiochip*
  CHECK_FALSE(has("PrivateNetwork=yes"));                // can0 lives in the host network namespace
  CHECK(unit.find("~@resources") == std::string::npos);  // holds sched_setscheduler, sched_setaffinity
  CHECK(unit.find("~@memlock") == std::string::npos);    // holds mlockall
}

TEST_CASE("rispad.service bounds memory with room for the measured peak") {
  // README "Running on the board": peak VmHWM of rispad in the simulation with the largest plan there is, the
  // table of the slowest periodic wave (0.001 Hz, one 1000 s period: 145 MB), twice over while one such
  // program replaces another (rispactl program while running).
  constexpr double kPeakMiB = 2 * 145e6 / (1024.0 * 1024.0);
  const double high = mebibytes(unit_value("MemoryHigh"));
  const double max = mebibytes(unit_value("MemoryMax"));
  INFO("MemoryHigh=" << unit_value("MemoryHigh") << " MemoryMax=" << unit_value("MemoryMax"));
  CHECK(high >= 1.25 * kPeakMiB);  // throttling starts well above what a legitimate program needs
  CHECK(max > high);               // the hard stop only after throttling had its chance
  CHECK(max <= 1024);              // a bound that means something on the board (an SBC's RAM)
}

TEST_CASE("rispad.service gives \"other\" no access to the command socket") {
  const auto lines = rispa::testing::read_lines(RISPAD_UNIT_PATH);
  const auto has = [&](const std::string& line) {
    return std::find(lines.begin(), lines.end(), line) != lines.end();
  };
  CHECK(has("RuntimeDirectoryMode=0750"));  // /run/rispa: group rispa may reach the socket, others may not
  CHECK(has("UMask=0027"));
  CHECK(has("Group=rispa"));
  CHECK(has("ProtectProc=invisible"));
}

TEST_CASE("rispa-web.service passes systemd-analyze verify, exposure at most 3.0") {
  check_verifies(RISPA_WEB_UNIT_PATH, "rispa-web.service", "/usr/bin/rispa-web");
  CHECK(exposure_of(RISPA_WEB_UNIT_PATH, "rispa-web.service") <= 3.0);
}

TEST_CASE("rispa-web.service is unprivileged, never real-time, and serves loopback only") {
  const std::string unit = rispa::testing::read_file(RISPA_WEB_UNIT_PATH);
  CHECK_THAT(unit, Catch::Contains("\nUser=rispa\n") && Catch::Contains("\nRestrictRealtime=yes\n") &&
                       Catch::Contains("\nCapabilityBoundingSet=\n") &&
                       Catch::Contains("\nIPAddressDeny=any\n") &&
                       Catch::Contains("\nIPAddressAllow=localhost\n") &&
                       Catch::Contains("--listen 127.0.0.1:8080 --token-file /etc/rispa/web.token"));
  CHECK_THAT(unit, !Catch::Contains("CPUSchedulingPolicy") && !Catch::Contains("LimitRTPRIO"));
}
