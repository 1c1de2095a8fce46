// Signals against the running binary (real time, simulated rig, regulating, armed): the exit
// status and the log say what firmware/rispad/README.md "Signals" documents. One rispad per signal,
// all started together. (What the rig holds afterwards is checked in-process: test_signals.cpp.)

#include <catch2/catch.hpp>
#include <csignal>
#include <memory>
#include <string>
#include <vector>

#include "rispa/daemon/signal_policy.hpp"
#include "rispad_instance.hpp"

using namespace std::chrono_literals;
using rispa::testing::RispadInstance;

namespace {

struct Case {
  int signal;
  std::unique_ptr<RispadInstance> rispad;
};

std::vector<Case> start_all(const rispa::testing::ScratchDir& scratch, const std::vector<int>& signals) {
  std::vector<Case> cases;
  for (const int signal : signals) {
    cases.push_back({signal, std::make_unique<RispadInstance>(scratch, "sig" + std::to_string(signal))});
  }
  for (Case& c : cases) {
    const auto status = c.rispad->wait_status([](const nlohmann::json& s) {
      return s.value("state", "") == "running" && s.value("valve_enable", false);
    });
    INFO(rispa::daemon::signal_name(c.signal) << ": " << status.dump());
    REQUIRE(status["state"] == "running");
  }
  std::this_thread::sleep_for(500ms);  // into the wave: set-points well above 0
  return cases;
}

}  // namespace

TEST_CASE("rispad: SIGHUP, SIGQUIT, SIGUSR1/2, timers, SIGXCPU, SIGPWR, real-time signals vent and exit 0",
          "[daemon][signals][e2e]") {
  rispa::testing::ScratchDir scratch;
  auto cases = start_all(scratch, {SIGHUP, SIGQUIT, SIGUSR1, SIGUSR2, SIGALRM, SIGVTALRM, SIGPROF, SIGXCPU,
                                   SIGIO, SIGPWR, SIGSTKFLT, SIGRTMIN, SIGRTMAX});
  for (Case& c : cases) c.rispad->process().signal(c.signal);
  for (Case& c : cases) {
    const int code = c.rispad->process().wait_for(5000ms);
    const std::string err = c.rispad->process().err();
    const std::string name = rispa::daemon::signal_name(c.signal);
    INFO(name << ": " << err);
    CHECK(code == 0);
    CHECK(err.find("fault signal: safe state, all channels vented") != std::string::npos);
    CHECK(err.find("stopped by signal " + name + "\n") != std::string::npos);
    CHECK(err.find("ended in state safe") != std::string::npos);
  }
}

TEST_CASE("rispad: SIGPIPE, SIGXFSZ, SIGTSTP, SIGTTIN, SIGTTOU are ignored, the loop carries on",
          "[daemon][signals][e2e]") {
  rispa::testing::ScratchDir scratch;
  auto cases = start_all(scratch, {SIGPIPE, SIGXFSZ, SIGTSTP, SIGTTIN, SIGTTOU});
  std::vector<uint64_t> ticks;
  for (Case& c : cases) {
    ticks.push_back(c.rispad->request({{"cmd", "status"}})["ticks"].get<uint64_t>());
    c.rispad->process().signal(c.signal);
  }
  std::this_thread::sleep_for(300ms);
  for (std::size_t i = 0; i < cases.size(); ++i) {
    INFO(rispa::daemon::signal_name(cases[i].signal));
    int code = 0;
    REQUIRE_FALSE(cases[i].rispad->process().try_wait(code));
    const auto status = cases[i].rispad->request({{"cmd", "status"}});
    CHECK(status["state"] == "running");
    CHECK(status["ticks"].get<uint64_t>() > ticks[i] + 5);
    cases[i].rispad->process().signal(SIGTERM);
    CHECK(cases[i].rispad->process().wait_for(5000ms) == 0);
  }
}

TEST_CASE("rispad: the crash signals vent in the last-resort handler, then the process dies of the signal",
          "[daemon][signals][e2e]") {
  rispa::testing::ScratchDir scratch;
  // SIGSEGV, SIGBUS and SIGFPE are also the sanitizers' own (ASan/TSan report them and exit their
  // way after the re-raise); the others end the process by the signal in every build.
  const std::vector<int> sanitizer_signals = {SIGSEGV, SIGBUS, SIGFPE};
  auto cases = start_all(scratch, {SIGABRT, SIGILL, SIGTRAP, SIGSYS, SIGSEGV, SIGBUS, SIGFPE});
  for (Case& c : cases) c.rispad->process().signal(c.signal);
  for (Case& c : cases) {
    const int code = c.rispad->process().wait_for(10000ms);
    const std::string err = c.rispad->process().err();
    INFO(rispa::daemon::signal_name(c.signal) << ": exit " << code << ": " << err);
    CHECK(err.find("rispad: fatal signal: all channels vented, valve_enable low") != std::string::npos);
    const bool sanitizers_may_take_over =
        std::find(sanitizer_signals.begin(), sanitizer_signals.end(), c.signal) != sanitizer_signals.end();
    if (sanitizers_may_take_over) {
      CHECK(code != 0);
      CHECK(code != -1000);  // ended by itself, not by the test's timeout
    } else {
      CHECK(code == -c.signal);
    }
  }
}
