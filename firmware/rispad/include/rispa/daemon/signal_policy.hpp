#pragma once
// What rispad does with each signal (firmware/rispad/README.md "Signals"). No signal whose default
// action ends the process may end it with the valves pressurised:
//   stop    the shutdown flag: the next period trips `signal` (vented, valve_enable low), the loop
//           ends, exit 0 - the SIGTERM path (SIGTERM, SIGINT, SIGHUP, SIGQUIT, SIGUSR1/2, the
//           timers, SIGXCPU, SIGIO, SIGPWR, SIGSTKFLT, every real-time signal);
//   ignore  SIGPIPE (a write to a closed pipe fails with EPIPE), SIGXFSZ (a write over the file-size
//           limit fails with EFBIG; both counted as lost telemetry), and the terminal's stop
//           signals SIGTSTP/SIGTTIN/SIGTTOU (a frozen loop would leave the rig as it was);
//   crash   SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGTRAP, SIGSYS: the process cannot go on, so
//           the last-resort handler vents synchronously and the signal is re-raised (safety_hooks);
//   keep    default ignored/continue signals (SIGCHLD, SIGCONT, SIGURG, SIGWINCH) and the two that
//           cannot be caught (SIGKILL, SIGSTOP: the valve node vents by itself 100 ms after its last
//           set-point).

#include <cstdint>
#include <string>

namespace rispa::daemon {

enum class SignalPolicy : uint8_t { keep, stop, ignore, crash };

[[nodiscard]] SignalPolicy signal_policy(int signal) noexcept;
// "SIGHUP", "SIGRTMIN+3", "signal 99".
[[nodiscard]] std::string signal_name(int signal);

}  // namespace rispa::daemon
