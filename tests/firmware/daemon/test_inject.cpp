// Run-time fault injection through the real rispad and its socket (`rispactl inject`): every fault
// the simulated rig knows ends in `safe` with its fault named in status, and the rig's own devices
// vented (the valve node's outputs at 0 kPa, valve_enable low). One rispad per fault, all at once.

#include <sys/wait.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <csignal>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "rispa/daemon/sim_faults.hpp"
#include "rispad_instance.hpp"
#include "telemetry_csv.hpp"

using namespace std::chrono_literals;
using nlohmann::json;
using rispa::testing::RispadInstance;

namespace {

bool lists(const json& faults, const std::string& name) {
  for (const auto& fault : faults) {
    if (fault == name) return true;
  }
  return false;
}

int shell(const std::string& command_line) {
  const int status = std::system(command_line.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST_CASE("inject: every simulated fault by name ends in safe, named, with the rig vented",
          "[daemon][inject][e2e]") {
  rispa::testing::ScratchDir scratch;
  struct Case {
    const rispa::daemon::SimFaultInfo* info;
    std::unique_ptr<RispadInstance> rispad;
  };
  std::vector<Case> cases;
  for (const auto& info : rispa::daemon::sim_faults()) {
    // clear, and can_errors (a warning only: "CAN diagnostics*" below)
    if (std::string(info.trips).empty()) continue;
    cases.push_back({&info, std::make_unique<RispadInstance>(scratch, info.name)});
  }
  for (Case& c : cases) REQUIRE(c.rispad->wait_state("running")["state"] == "running");
  std::this_thread::sleep_for(500ms);  // into the wave: valves pressurised
  for (Case& c : cases) {
    json request = {{"cmd", "inject"}, {"fault", c.info->name}};
    if (c.info->per_hcs) request["hcs"] = 2;
    const json reply = c.rispad->request(request);
    INFO(c.info->name << ": " << reply.dump());
    CHECK(reply["ok"] == true);
    CHECK(reply["trips"] == c.info->trips);
  }
  const json vented = {0.0, 0.0, 0.0, 0.0, 0.0};
  for (Case& c : cases) {
    const std::string trips = c.info->trips;
    // A regulator stuck open passes full supply whatever it is told (the relief valve's case); the
    // set-points and the enable line still vent, and every other channel reads 0.
    json expected = vented;
    if (c.info->fault == rispa::daemon::SimFault::valve_stuck_open) expected[1] = 100.0;
    const json status = c.rispad->wait_status([&](const json& s) {
      return s.value("state", "") == "safe" && lists(s["faults"], trips) &&
             s["rig"]["outputs_kpa"] == expected;
    });
    INFO(c.info->name << ": " << status.dump());
    CHECK(status["state"] == "safe");
    CHECK(lists(status["faults"], trips));
    CHECK(status["reason"].contains("fault"));
    CHECK(status["valve_enable"] == false);
    CHECK(status["rig"]["outputs_kpa"] == expected);
    // A failed enable line cannot be driven low any more: the 0 kPa set-points vent the rig. On a dead
    // CAN bus (bus-off) the node keeps its last set-points but vents: unpowered, then its RPDO timeout.
    if (c.info->fault != rispa::daemon::SimFault::enable_line_failed) {
      CHECK(status["rig"]["valve_enable"] == false);
    } else {
      CHECK(status["rig"]["setpoints_raw"] == json{0, 0, 0, 0, 0});
    }
  }

  // clear, then reset: idle again (the e-stop released).
  RispadInstance& estop = *std::find_if(cases.begin(), cases.end(), [](const Case& c) {
                             return c.info->fault == rispa::daemon::SimFault::estop;
                           })->rispad;
  CHECK(estop.request({{"cmd", "inject"}, {"fault", "clear"}})["ok"] == true);
  std::this_thread::sleep_for(200ms);
  CHECK(estop.request({{"cmd", "reset"}})["ok"] == true);
  CHECK(estop.wait_state("idle")["state"] == "idle");

  // Wrong requests: an error naming the valid faults, the loop untouched.
  const json unknown = estop.request({{"cmd", "inject"}, {"fault", "meteor"}});
  CHECK(unknown["ok"] == false);
  CHECK(unknown["error"].get<std::string>().find("valid: list, clear, sensor_nack") != std::string::npos);
  CHECK(estop.request({{"cmd", "inject"}, {"fault", "sensor_stuck"}, {"hcs", 6}})["ok"] == false);
  CHECK(estop.request({{"cmd", "inject"}, {"fault", "estop"}, {"hcs", 1}})["ok"] == false);
  CHECK(estop.request({{"cmd", "inject"}})["ok"] == false);
  const json list = estop.request({{"cmd", "inject"}, {"fault", "list"}});
  CHECK(list["faults"].size() == rispa::daemon::sim_faults().size());
  CHECK(estop.request({{"cmd", "status"}})["state"] == "idle");

  // The command-line client.
  const std::string ctl = std::string(RISPACTL_PATH) + " --socket " + estop.socket() + " inject ";
  CHECK(shell(ctl + "list > /dev/null") == 0);
  CHECK(shell(ctl + "meteor > /dev/null") == 1);
  CHECK(shell(ctl + "sensor_saturated hcs=3 > /dev/null") == 0);
  CHECK(estop.wait_state("safe")["reason"]["fault"] == "sensor_saturated");

  for (Case& c : cases) {
    c.rispad->process().signal(SIGTERM);
    CHECK(c.rispad->process().wait_for(5000ms) == 1);  // ended with a device fault latched
  }
}

TEST_CASE(
    "CAN diagnostics: bus state, error counters, txqueuelen and ENOBUFS in stats and telemetry, and the "
    "warning before error-passive",
    "[daemon][inject][e2e]") {
  rispa::testing::ScratchDir scratch;
  const std::string telemetry = scratch.file("can.csv");
  RispadInstance rispad(scratch, "can", {"--telemetry", telemetry});
  REQUIRE(rispad.wait_state("running")["state"] == "running");
  const auto can_stats = [&rispad] { return rispad.request({{"cmd", "stats"}})["can"]; };
  json can = can_stats();
  INFO(can.dump());
  CHECK(can["interface"] == "vcan0");
  CHECK(can["state"] == "error_active");
  CHECK(can["counters_known"] == true);
  CHECK(can["tx_errors"] == 0);
  CHECK(can["txqueuelen"] == 10);
  CHECK(can["tx_enobufs"] == 0);

  // The counters climb to 100 (error-warning): read within the 1 s poll, a warning logged, no fault.
  json reply = rispad.request({{"cmd", "inject"}, {"fault", "can_errors"}});
  CHECK(reply["ok"] == true);
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (can_stats()["tx_errors"] != 100 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(50ms);
  can = can_stats();
  CHECK(can["state"] == "error_warning");
  CHECK(can["tx_errors"] == 100);
  std::this_thread::sleep_for(100ms);  // the warning is logged right after the reading is published
  CHECK(rispad.process().err().find("warning: CAN vcan0: error counters climbing (transmit 100, receive 0, "
                                    "state error_warning)") != std::string::npos);
  CHECK(rispad.request({{"cmd", "status"}})["state"] == "running");

  // Two sends refused with ENOBUFS: counted (and the missed actuation trips its fault, as before).
  reply = rispad.request({{"cmd", "inject"}, {"fault", "missed_actuation"}});
  CHECK(reply["trips"] == "actuation_missed");
  CHECK(rispad.wait_state("safe")["state"] == "safe");
  CHECK(can_stats()["tx_enobufs"] == 2);

  rispad.process().signal(SIGTERM);
  CHECK(rispad.process().wait_for(10s) == 1);  // the run ended in a fault's safe state
  const rispa::testing::TelemetryCsv csv(telemetry);
  REQUIRE(csv.size() > 0);
  const std::size_t last = csv.size() - 1;
  CHECK(csv.text(0, "can_state") == "error_active");
  CHECK(csv.text(last, "can_state") == "error_warning");
  CHECK(csv.number(last, "can_tec") == 100);
  CHECK(csv.number(last, "can_rec") == 0);
  CHECK(csv.number(0, "can_enobufs") == 0);
  CHECK(csv.number(last, "can_enobufs") == 2);
}
