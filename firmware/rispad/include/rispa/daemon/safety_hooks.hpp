#pragma once
// Last-resort safe state: std::terminate (an exception escaping a thread, a noexcept violation) and
// the crash signals (SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGTRAP, SIGSYS: signal_policy.hpp)
// vent every channel and drop valve_enable synchronously, then the process ends as it would have:
// terminate aborts, a crash signal is re-raised under the disposition that was in place before
// (the default: the process dies of that signal).

#include "rispa/daemon/hardware.hpp"

namespace rispa::daemon {

// Registers the hardware to vent from the terminate handler and the crash-signal handler (null to
// unregister) and installs the terminate handler (once). The hardware is vented at most once.
void set_last_resort_hardware(Hardware* hardware) noexcept;

// Installs the crash-signal handler for `signal`, remembering the disposition it replaces.
void install_crash_handler(int signal) noexcept;

}  // namespace rispa::daemon
