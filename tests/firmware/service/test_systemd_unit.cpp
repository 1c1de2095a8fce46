// config/rispad.service: systemd-analyze verify must pass and the offline security exposure must
// stay <= 3.0, without hardening away what the daemon needs (real time, I2C/GPIO, CAN).
#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <string>

#include "../../support/skip.hpp"
#include "test_helpers.hpp"

namespace {

struct Output {
  int exit_code = -1;
  std::string text;  // stdout and stderr
};

Output run(const std::string& command) {
  Output out;
  std::FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  REQUIRE(pipe != nullptr);
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0;) out.text.append(buffer, n);
  const int status = ::pclose(pipe);
  out.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

void require_systemd_analyze() {
  if (std::system("command -v systemd-analyze > /dev/null 2>&1") != 0) {
    rispa::testing::skip_test("systemd-analyze is not installed (package systemd)");
  }
}

}  // namespace

TEST_CASE("rispad.service passes systemd-analyze verify") {
  require_systemd_analyze();
  // verify checks that ExecStart's binary exists; /usr/bin/rispad is not installed on a build
  // machine, so a copy with ExecStart=/bin/true (same arguments) is verified instead.
  rispa::testing::TempDir dir;
  const std::string unit = rispa::testing::read_file(RISPAD_UNIT_PATH);
  const std::string rewritten = std::regex_replace(unit, std::regex("^ExecStart=/usr/bin/rispad", std::regex::multiline), "ExecStart=/bin/true");
  REQUIRE(rewritten != unit);
  const std::string copy = dir.file("rispad.service");
  std::ofstream(copy) << rewritten;
  const Output out = run("systemd-analyze verify " + copy);
  INFO(out.text);
  CHECK(out.exit_code == 0);
  CHECK(out.text.find("rispad.service:") == std::string::npos);  // no warnings about the unit
}

TEST_CASE("rispad.service security exposure is at most 3.0") {
  require_systemd_analyze();
  const Output out = run(std::string("systemd-analyze security --offline=true ") + RISPAD_UNIT_PATH);
  std::smatch match;
  const std::regex overall("Overall exposure level for rispad\\.service: ([0-9.]+)");
  INFO(out.text);
  REQUIRE(std::regex_search(out.text, match, overall));
  const double exposure = std::stod(match[1]);
  std::printf("rispad.service exposure: %.1f (systemd-analyze security --offline=true)\n", exposure);
  CHECK(exposure <= 3.0);
}

TEST_CASE("rispad.service keeps real time, devices and CAN") {
  const std::string unit = rispa::testing::read_file(RISPAD_UNIT_PATH);
  const auto has = [&](const std::string& line) {
    return std::regex_search(unit, std::regex("^" + line + "$", std::regex::multiline));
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
  CHECK_FALSE(has("PrivateDevices=yes"));   // would hide /dev/i2c-* and /dev/gpiochip*
  CHECK_FALSE(has("PrivateNetwork=yes"));   // can0 lives in the host network namespace
  CHECK(unit.find("~@resources") == std::string::npos);  // holds sched_setscheduler, sched_setaffinity
  CHECK(unit.find("~@memlock") == std::string::npos);    // holds mlockall
}
