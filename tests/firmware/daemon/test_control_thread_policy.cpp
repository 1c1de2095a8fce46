// The control thread's scheduling policy in each mode: SCHED_FIFO at [rt] priority in real time (where the
// machine allows it), the normal policy in virtual time, whose loop never sleeps and would otherwise starve
// the plan builder and telemetry writer it waits for, and every other process on its CPU.
#include <sched.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <string>

#include "../../support/text_file.hpp"
#include "rispad_instance.hpp"

namespace {

// How many of the process's threads run under SCHED_FIFO.
int fifo_threads(pid_t pid) {
  int count = 0;
  for (const auto& task : std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/task")) {
    const pid_t tid = static_cast<pid_t>(std::stol(task.path().filename().string()));
    if (::sched_getscheduler(tid) == SCHED_FIFO) ++count;
  }
  return count;
}

bool sched_fifo_step_ok(const nlohmann::json& status) {
  for (const auto& step : status.at("rt").at("steps")) {
    if (step.at("name") == "sched_fifo") return step.at("ok").get<bool>();
  }
  return false;
}

bool has_step(const nlohmann::json& status, const std::string& name) {
  for (const auto& step : status.at("rt").at("steps")) {
    if (step.at("name") == name) return true;
  }
  return false;
}

}  // namespace

TEST_CASE("the control thread is SCHED_FIFO in real time and keeps the normal policy in virtual time",
          "[daemon][rt][e2e]") {
  rispa::testing::ScratchDir scratch("rispa-policy");
  {
    // [rt] cpu set, as on a board with an isolated CPU: virtual time leaves the affinity alone too.
    std::string config = rispa::testing::read_file(std::string(RISPA_SOURCE_DIR) + "/config/sim.toml");
    const std::size_t cpu = config.find("cpu = -1");
    REQUIRE(cpu != std::string::npos);
    config.replace(cpu, 8, "cpu = 0");
    rispa::testing::write_file(scratch.file("pinned.toml"), config);
    rispa::testing::RispadInstance rispad(scratch, "virtual", {"--virtual-time"}, {},
                                          scratch.file("pinned.toml"));
    const nlohmann::json status = rispad.wait_state("running");  // sim.toml arms its program at start
    REQUIRE(status.value("state", "") == "running");
    INFO(status.at("rt").dump());
    CHECK_FALSE(has_step(status, "sched_fifo"));
    CHECK_FALSE(has_step(status, "cpu_affinity"));
    CHECK(fifo_threads(rispad.process().pid()) == 0);
  }
  rispa::testing::RispadInstance rispad(scratch, "real");
  const nlohmann::json status = rispad.wait_state("running");
  REQUIRE(status.value("state", "") == "running");
  INFO(status.at("rt").dump());
  REQUIRE(has_step(status, "sched_fifo"));
  if (!sched_fifo_step_ok(status)) {
    WARN("SKIPPED: this machine refuses SCHED_FIFO (see the rt steps): the real-time half is not checked");
    return;
  }
  CHECK(fifo_threads(rispad.process().pid()) == 1);
}
