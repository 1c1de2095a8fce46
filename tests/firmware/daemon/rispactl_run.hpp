#pragma once
// Runs the rispactl binary against a daemon's socket through sh, as an operator would type it: exit code and
// output (stdout and stderr, captured in `out_path`) and how long it took. For the tests of
// daemon_process_tests (RISPACTL_PATH). A rispactl that hangs is killed after kRispactlTimeoutS, exit code
// 124 (timeout(1)): its test fails after three minutes rather than at ctest's 25-minute default.

#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <string>

#include "process.hpp"

namespace rispa::testing {

struct Ctl {
  int code = -1;
  std::string out;
  std::chrono::milliseconds took{0};
};

// Far above the longest command of the tests: the whole identify test, two rigs with a calibration and an
// identification each, took 31 s under ASan+UBSan in the cold run of 2026-12-24 (8852cac).
inline constexpr int kRispactlTimeoutS = 180;

inline Ctl rispactl(const std::string& socket, const std::string& args, const std::string& out_path) {
  const auto start = std::chrono::steady_clock::now();
  const int status = std::system(("timeout --kill-after=5 " + std::to_string(kRispactlTimeoutS) + " " +
                                  std::string(RISPACTL_PATH) + " --socket " + socket + " " + args + " > " +
                                  out_path + " 2>&1")
                                     .c_str());
  const auto took =
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - start);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_file(out_path), took};
}

}  // namespace rispa::testing
