// The "inject" command at the DaemonCommands level: refused on the board backend (which cannot
// start here without its devices), and on the simulated rig a request word the control thread takes
// (a stand-in thread here), never a device touched from the socket thread.

#include <atomic>
#include <catch2/catch.hpp>
#include <thread>

#include "rispa/daemon/command_handler.hpp"
#include "rispa/daemon/configuration.hpp"
#include "rispa/daemon/sim_faults.hpp"

using nlohmann::json;

namespace {

rispa::daemon::Configuration load(const char* name) {
  return rispa::daemon::load_configuration(std::string(RISPA_SOURCE_DIR) + "/config/" + name);
}

}  // namespace

TEST_CASE("inject is refused on the board backend", "[daemon][inject]") {
  const auto configuration = load("rispa.toml");
  rispa::daemon::Mailbox mailbox;
  rispa::daemon::PublishedStatus status;
  rispa::daemon::DaemonCommands commands(configuration, mailbox, status, nullptr, nullptr);
  const json reply = commands.handle("inject", {{"cmd", "inject"}, {"fault", "estop"}}).reply;
  CHECK(reply["ok"] == false);
  CHECK(
      reply["error"] ==
      "inject works only with the simulated rig ([hardware] backend = \"sim\"); this rispad drives the board "
      "(backend linux)");
  CHECK(commands.handle("inject", {{"cmd", "inject"}, {"fault", "list"}}).reply["ok"] == false);
}

TEST_CASE("inject on the simulated rig posts one request word that the control thread takes",
          "[daemon][inject]") {
  const auto configuration = load("sim.toml");
  rispa::daemon::Mailbox mailbox;
  rispa::daemon::PublishedStatus status;
  rispa::daemon::SimFaultRequests requests;
  rispa::daemon::DaemonCommands commands(configuration, mailbox, status, nullptr, nullptr,
                                         std::chrono::milliseconds(200));
  commands.set_sim_faults(&requests);

  // Nobody takes it: a bounded wait, then an error.
  CHECK(commands.handle("inject", {{"cmd", "inject"}, {"fault", "estop"}}).reply["ok"] == false);

  std::atomic<bool> done{false};
  std::atomic<int> taken_fault{-1};
  std::atomic<std::size_t> taken_index{99};
  std::thread control([&] {
    while (!done) {
      rispa::daemon::SimFault fault{};
      std::size_t index = 0;
      if (requests.take(fault, index)) {
        taken_fault = static_cast<int>(fault);
        taken_index = index;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  const json reply =
      commands.handle("inject", {{"cmd", "inject"}, {"fault", "sensor_stuck"}, {"hcs", 4}}).reply;
  done = true;
  control.join();
  INFO(reply.dump());
  CHECK(reply["ok"] == true);
  CHECK(reply["trips"] == "sensor_stale");
  CHECK(reply["hcs"] == 4);
  CHECK(taken_fault == static_cast<int>(rispa::daemon::SimFault::sensor_stuck));
  CHECK(taken_index == 3);
}

TEST_CASE("a scheduled inject waits for a running program's clock to reach at_s", "[daemon][inject]") {
  const auto configuration = load("sim.toml");
  rispa::daemon::Mailbox mailbox;
  rispa::daemon::PublishedStatus status;
  rispa::daemon::SimFaultRequests requests;
  rispa::daemon::DaemonCommands commands(configuration, mailbox, status, nullptr, nullptr);
  commands.set_sim_faults(&requests);

  // Answered at once: nothing takes it until the program clock gets there.
  const json reply =
      commands.handle("inject", {{"cmd", "inject"}, {"fault", "sensor_stuck"}, {"hcs", 2}, {"at_s", 20.0}})
          .reply;
  INFO(reply.dump());
  CHECK(reply["ok"] == true);
  CHECK(reply["at_s"] == 20.0);
  rispa::daemon::SimFault fault{};
  std::size_t index = 0;
  CHECK_FALSE(requests.take(fault, index));         // no program running
  CHECK_FALSE(requests.take(fault, index, 19.98));  // not yet
  REQUIRE(requests.take(fault, index, 20.0));       // due
  CHECK(fault == rispa::daemon::SimFault::sensor_stuck);
  CHECK(index == 1);
  CHECK_FALSE(requests.take(fault, index, 21.0));  // taken once

  // A later request replaces one still waiting; an immediate one is taken with or without a program.
  (void)requests.post(rispa::daemon::SimFault::estop, 0, 50.0);
  (void)requests.post(rispa::daemon::SimFault::emcy, 0);
  REQUIRE(requests.take(fault, index));
  CHECK(fault == rispa::daemon::SimFault::emcy);
  CHECK_FALSE(requests.take(fault, index, 60.0));

  for (const json& bad : {json(-1.0), json(2e6), json("20"), json(nullptr)}) {
    const json refused =
        commands.handle("inject", {{"cmd", "inject"}, {"fault", "estop"}, {"at_s", bad}}).reply;
    INFO(bad.dump());
    CHECK(refused["ok"] == false);
    CHECK(refused["error"] == "inject: at_s is a program time in seconds, in [0, 1000000]");
  }
}
