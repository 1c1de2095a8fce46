// rispad --check-rt on this machine: every readiness line, a measured histogram, and the exit status the
// lines give. The build and CI machines run a non-RT kernel, which must show as a warning with its fix.
#include <sys/utsname.h>

#include <catch2/catch.hpp>
#include <string>

#include "process.hpp"

namespace {

bool running_preempt_rt() {
  utsname names{};
  return ::uname(&names) == 0 && std::string(names.version).find("PREEMPT_RT") != std::string::npos;
}

}  // namespace

TEST_CASE("rispad --check-rt reports each readiness line and measures wake-up latency",
          "[daemon][check_rt][e2e]") {
  rispa::testing::ScratchDir scratch;
  std::string out;
  std::string err;
  const int code = rispa::testing::run(
      {RISPAD_PATH, "--check-rt=1", "--config", std::string(RISPA_SOURCE_DIR) + "/config/sim.toml"},
      scratch.file("check-rt"), &out, &err);
  INFO(out << err);
  for (const char* check : {"preemption", "rt_throttling", "cpu_isolation", "cpu_governor", "rlimit_rtprio",
                            "rlimit_memlock", "rt_group_budget", "wakeup_latency"}) {
    CHECK(out.find(std::string(check) + ": ") != std::string::npos);
  }
  CHECK(out.find("wake-up latency histogram") != std::string::npos);
  CHECK(out.find("  rispad:     n 50: ") != std::string::npos);  // 1 s at 50 Hz
  CHECK(out.find("  cyclictest: ") != std::string::npos);
  if (!running_preempt_rt()) {
    CHECK(out.find("warn  preemption: not a PREEMPT_RT kernel") != std::string::npos);
    CHECK(out.find("fix: install the real-time kernel (Debian: apt install linux-image-rt-arm64)") !=
          std::string::npos);
  }
  const bool failed_line = out.find("\nfail  ") != std::string::npos;
  CHECK(code == (failed_line ? 1 : 0));
}

TEST_CASE("rispad --check-rt refuses a duration that is no number of seconds", "[daemon][check_rt][e2e]") {
  rispa::testing::ScratchDir scratch;
  std::string err;
  for (const char* bad : {"--check-rt=abc", "--check-rt=-1", "--check-rt=1e9"}) {
    CHECK(rispa::testing::run({RISPAD_PATH, bad}, scratch.file("bad"), nullptr, &err) == 2);
    CHECK(err.find("--check-rt: the measurement's duration must be 0 ... 3600 s") != std::string::npos);
  }
}
