// Signals against a regulating rig (valves pressurised, valve_enable high): every signal either
// goes through the SIGTERM path (the next period trips `signal`: vented, valve_enable low, the
// loop ends), is ignored (the loop carries on), or, for the crash signals, vents synchronously in
// the last-resort handler and ends the process with that signal (signal_policy.hpp). Each signal
// in a forked child, which installs rispad's handlers and sends the signal to itself; the parent
// reads what the simulated rig holds afterwards.

#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <csignal>
#include <cstdio>
#include <string>

#include "../../support/forked_child.hpp"
#include "rispa/daemon/daemon.hpp"
#include "rispa/daemon/safety_hooks.hpp"
#include "rispa/daemon/signal_policy.hpp"
#include "sim_rig.hpp"

using rispa::daemon::SignalPolicy;

namespace {

int g_signal_report_fd = -1;
rispa::testing::SimRig* g_signalled_rig = nullptr;

void report(const std::string& line) { (void)!::write(g_signal_report_fd, line.data(), line.size()); }

// Stands in for the default disposition the crash handler re-raises under: report, then die of it.
// In a signal handler: formatted without allocating.
extern "C" void report_and_die(int signal) {
  auto& board = g_signalled_rig->sim().board();
  char line[128];
  int n =
      std::snprintf(line, sizeof line, "after enable=%d setpoints=", board.valve_enable().value() ? 1 : 0);
  for (std::size_t i = 0; i < 5 && n > 0 && n < static_cast<int>(sizeof line); ++i) {
    n += std::snprintf(line + n, sizeof line - static_cast<std::size_t>(n), i < 4 ? "%u," : "%u\n",
                       static_cast<unsigned>(board.node().setpoint_raw(i)));
  }
  if (n > 0) (void)!::write(g_signal_report_fd, line, static_cast<std::size_t>(n));
  ::signal(signal, SIG_DFL);
  ::raise(signal);
}

// The rig is built (and regulating) in the parent; each child inherits a copy.
rispa::testing::ChildOutcome send_to_child(rispa::testing::SimRig& rig, int signal) {
  return rispa::testing::run_in_forked_child([&rig, signal](int report_fd) {
    g_signal_report_fd = report_fd;
    g_signalled_rig = &rig;
    report("before " + rig.devices_line() + "\n");
    ::signal(signal, report_and_die);  // the "previous" disposition of the crash signals
    rispa::daemon::install_signal_handlers();
    rispa::daemon::set_last_resort_hardware(&rig.hardware());
    ::kill(::getpid(), signal);
    for (int i = 0; i < 5 && !rig.loop().finished(); ++i) rig.step();
    report("after " + rig.devices_line() + " state=" + rispa::daemon::to_string(rig.loop().state()) +
           " finished=" + std::to_string(rig.loop().finished() ? 1 : 0) + "\n");
    ::_exit(0);
  });
}

}  // namespace

TEST_CASE("every signal whose default action ends the process has a policy", "[daemon][signals]") {
  // Signals whose default is to ignore, continue, or that cannot be caught: the only ones kept.
  const auto harmless_or_uncatchable = [](int signal) {
    return signal == SIGCHLD || signal == SIGCONT || signal == SIGURG || signal == SIGWINCH ||
           signal == SIGKILL || signal == SIGSTOP;
  };
  for (int signal = 1; signal <= SIGRTMAX; ++signal) {
    if (signal > SIGSYS && signal < SIGRTMIN) continue;  // glibc's internal real-time signals
    INFO(rispa::daemon::signal_name(signal));
    CHECK((rispa::daemon::signal_policy(signal) == SignalPolicy::keep) == harmless_or_uncatchable(signal));
  }
  CHECK(rispa::daemon::signal_name(SIGHUP) == "SIGHUP");
  CHECK(rispa::daemon::signal_name(SIGRTMIN + 2) == "SIGRTMIN+2");
}

TEST_CASE(
    "signals against a regulating rig: vented through the SIGTERM path, ignored, or vented before dying",
    "[daemon][signals]") {
  rispa::daemon::LoopServices services;
  services.shutdown = &rispa::daemon::shutdown_flag();
  rispa::testing::SimRig rig(R"({"type":"regulation","target_mm":[15],"time_s":3})", services);
  rig.step(50);
  REQUIRE(rig.loop().state() == rispa::daemon::State::running);
  const std::string vented = "after enable=0 setpoints=0,0,0,0,0";
  for (int signal = 1; signal <= SIGRTMAX; ++signal) {
    const SignalPolicy policy = rispa::daemon::signal_policy(signal);
    if (policy == SignalPolicy::keep || (signal > SIGSYS && signal < SIGRTMIN)) continue;
    const rispa::testing::ChildOutcome outcome = send_to_child(rig, signal);
    INFO(rispa::daemon::signal_name(signal) << ": " << outcome.report);
    CHECK(outcome.report.find("before enable=1 setpoints=") != std::string::npos);
    CHECK(outcome.report.find("before enable=1 setpoints=0,0,0,0,0") == std::string::npos);
    switch (policy) {
      case SignalPolicy::stop:
        CHECK(WIFEXITED(outcome.status));
        CHECK(outcome.report.find(vented + " state=safe finished=1\n") != std::string::npos);
        break;
      case SignalPolicy::ignore:  // the loop carries on regulating
        CHECK(WIFEXITED(outcome.status));
        CHECK(outcome.report.find("state=running finished=0\n") != std::string::npos);
        CHECK(outcome.report.find(vented) == std::string::npos);
        break;
      case SignalPolicy::crash:  // vented in the handler, then the process dies of the signal
        CHECK(WIFSIGNALED(outcome.status));
        CHECK((WIFSIGNALED(outcome.status) && WTERMSIG(outcome.status) == signal));
        CHECK(outcome.report.find(vented + "\n") != std::string::npos);
        break;
      case SignalPolicy::keep:
        break;
    }
  }
}
