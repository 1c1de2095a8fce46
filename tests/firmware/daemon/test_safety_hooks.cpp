// The last resort (safety_hooks.hpp): an exception escaping any thread while armed ends in
// std::terminate, whose handler vents every channel and drops valve_enable before the process
// aborts. Run in a forked child, since the process does not survive; the handler that was in place
// before the hook (the hook calls it after venting) reports what the simulated rig saw to the parent.

#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <string>
#include <thread>

#include "../../support/forked_child.hpp"
#include "rispa/daemon/safety_hooks.hpp"
#include "sim_rig.hpp"

namespace {

int g_hook_report_fd = -1;
rispa::testing::SimRig* g_hook_rig = nullptr;

void write_line(const std::string& line) { (void)!::write(g_hook_report_fd, line.data(), line.size()); }

[[noreturn]] void report_and_exit() {
  write_line("after " + g_hook_rig->devices_line() + "\n");
  ::_exit(0);
}

// The child: a rig regulating to 15 mm (valves open, enable high), then a thread that throws.
[[noreturn]] void child(int fd) {
  g_hook_report_fd = fd;
  rispa::testing::SimRig rig(R"({"type":"regulation","target_mm":[15],"time_s":3})");
  g_hook_rig = &rig;
  rig.step(50);
  write_line("before " + rig.devices_line() + "\n");
  std::set_terminate(report_and_exit);  // becomes the handler the hook calls after venting
  rispa::daemon::set_last_resort_hardware(&rig.hardware());
  std::thread([] { throw std::runtime_error("escaped a thread"); }).join();
  write_line("not terminated\n");
  ::_exit(1);
}

}  // namespace

TEST_CASE("an exception escaping a thread while armed vents every channel and drops valve_enable",
          "[daemon][safety]") {
  const auto [report, status] = rispa::testing::run_in_forked_child(child);
  INFO(report);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
  // Regulating: enable high and pressure commanded; after the hook: enable low, every set-point 0.
  CHECK(report.find("before enable=1 setpoints=") != std::string::npos);
  CHECK(report.find("before enable=1 setpoints=0,0,0,0,0") == std::string::npos);
  CHECK(report.find("after enable=0 setpoints=0,0,0,0,0\n") != std::string::npos);
}
