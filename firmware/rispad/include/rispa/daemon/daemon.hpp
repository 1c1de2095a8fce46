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
#include "rispa/daemon/protocol.hpp"

namespace rispa::daemon {

struct DaemonOptions {
  bool virtual_time = false;
  double duration_s = 0.0;             // 0: until stopped
  std::string telemetry_path;          // "" : none
  std::string socket_path;             // "" : the configuration's
  std::optional<ProgramSpec> program;  // replaces [program]'s spec
  std::optional<Protocol> protocol;    // --protocol or [protocol] file: runs instead of the program
};

// The path of the per-phase summary beside a telemetry file.
[[nodiscard]] std::string summary_path(const std::string& telemetry_path);

enum ExitCode : int { kExitOk = 0, kExitFault = 1, kExitUsage = 2, kExitTelemetryLost = 3 };

// Returns the process exit code: 0 a normal end (duration, signal), 1 a fault or refused start,
// 3 a normal end whose telemetry file misses records (write errors; in virtual time also drops).
int run_daemon(const Configuration& configuration, const DaemonOptions& options);

// SIGTERM, SIGINT and every other `stop` signal (signal_policy.hpp) set this flag (async-signal-safe);
// the loop vents and ends. install_signal_handlers() applies signal_policy() to every signal.
std::atomic<bool>& shutdown_flag() noexcept;
// The first signal that set the flag (0: none).
int stop_signal() noexcept;
void install_signal_handlers();

}  // namespace rispa::daemon
