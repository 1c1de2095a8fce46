#include "rispa/daemon/signal_policy.hpp"

#include <csignal>
#include <cstring>

namespace rispa::daemon {

SignalPolicy signal_policy(int signal) noexcept {
  if (signal >= SIGRTMIN && signal <= SIGRTMAX) return SignalPolicy::stop;
  switch (signal) {
    case SIGTERM:
    case SIGINT:
    case SIGHUP:
    case SIGQUIT:
    case SIGUSR1:
    case SIGUSR2:
    case SIGALRM:
    case SIGVTALRM:
    case SIGPROF:
    case SIGXCPU:  // also RLIMIT_RTTIME: the real-time thread ran too long without sleeping
    case SIGIO:    // = SIGPOLL
    case SIGPWR:
    case SIGSTKFLT:
      return SignalPolicy::stop;
    case SIGPIPE:
    case SIGXFSZ:
    case SIGTSTP:
    case SIGTTIN:
    case SIGTTOU:
      return SignalPolicy::ignore;
    case SIGSEGV:
    case SIGBUS:
    case SIGFPE:
    case SIGILL:
    case SIGABRT:
    case SIGTRAP:
    case SIGSYS:
      return SignalPolicy::crash;
    default:
      return SignalPolicy::keep;
  }
}

std::string signal_name(int signal) {
  if (signal >= SIGRTMIN && signal <= SIGRTMAX) return "SIGRTMIN+" + std::to_string(signal - SIGRTMIN);
  const char* abbreviation = sigabbrev_np(signal);
  return abbreviation != nullptr ? std::string("SIG") + abbreviation : "signal " + std::to_string(signal);
}

}  // namespace rispa::daemon
