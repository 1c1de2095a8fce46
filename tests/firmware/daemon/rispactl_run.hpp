#pragma once
// Runs the rispactl binary against a daemon's socket through sh, as an operator would type it: exit code and
// output (stdout and stderr, captured in `out_path`). For the tests of daemon_process_tests (RISPACTL_PATH).

#include <sys/wait.h>

#include <cstdlib>
#include <string>

#include "process.hpp"

namespace rispa::testing {

struct Ctl {
  int code = -1;
  std::string out;
};

inline Ctl rispactl(const std::string& socket, const std::string& args, const std::string& out_path) {
  const int status = std::system(
      (std::string(RISPACTL_PATH) + " --socket " + socket + " " + args + " > " + out_path + " 2>&1").c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_text(out_path)};
}

}  // namespace rispa::testing
