#pragma once
// rispad as a whole: builds the hardware (Linux drivers or the simulated rig, from the
// configuration), the program, telemetry, the control thread (RT set-up, then the loop on a real
// or virtual clock), the command socket and the systemd notifications; runs until the duration
// ends, a signal arrives or `shutdown` is requested, and always ends vented.

#include <atomic>
#include <memory>
#include <optional>
#include <string>

#include "rispa/daemon/configuration.hpp"

namespace rispa::daemon {

struct DaemonOptions {
  bool virtual_time = false;
  double duration_s = 0.0;                 // 0: until stopped
  std::string telemetry_path;              // "" : none
  std::string socket_path;                 // "" : the configuration's
  std::optional<ProgramSpec> program;      // replaces [program]'s spec
};

enum ExitCode : int { kExitOk = 0, kExitFault = 1, kExitUsage = 2 };

// Returns the process exit code: 0 a normal end (duration, signal), 1 a fault or refused start.
int run_daemon(const Configuration& configuration, const DaemonOptions& options);

// SIGTERM / SIGINT set this flag (async-signal-safe); the loop vents and ends.
std::atomic<bool>& shutdown_flag() noexcept;
void install_signal_handlers();

}  // namespace rispa::daemon
