#include "rispa/daemon/safety_hooks.hpp"

#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string_view>

#include "rispa/service/periodic_clock.hpp"

namespace rispa::daemon {
namespace {

// The crash signal handler and the terminate handler get nothing from their caller: what they use is global.
std::atomic<Hardware*> g_hardware{nullptr};   // NOLINT(cppcoreguidelines-avoid-non-const-global-variables)
std::terminate_handler g_previous = nullptr;  // NOLINT(cppcoreguidelines-avoid-non-const-global-variables)
constexpr int kMaxSignal = 65;                // above SIGRTMAX (64 on Linux)
// NOLINTNEXTLINE(cppcoreguidelines-avoid-non-const-global-variables): see above
std::array<struct sigaction, kMaxSignal> g_previous_actions{};

// Whoever gets here first vents (the exchange makes it once). The drivers' vent path is plain
// stores and system calls (CAN write, GPIO ioctl): as close to async-signal-safe as a vent can be.
bool vent_once() noexcept {
  Hardware* hardware = g_hardware.exchange(nullptr);
  if (hardware == nullptr) return false;
  hardware->vent_now(std::chrono::nanoseconds{service::monotonic_now_ns()});
  return true;
}

[[noreturn]] void vent_and_abort() noexcept {
  if (vent_once()) std::fputs("rispad: terminate: all channels vented, valve_enable low\n", stderr);
  if (g_previous != nullptr) g_previous();
  std::abort();
}

extern "C" void on_crash_signal(int signal) {
  if (vent_once()) {
    static constexpr std::string_view kLine = "rispad: fatal signal: all channels vented, valve_enable low\n";
    [[maybe_unused]] const ssize_t written = ::write(STDERR_FILENO, kLine.data(), kLine.size());
  }
  // Back to what was there before (the default action), then re-raise: the signal stays pending
  // while this handler runs and ends the process on return. A fault re-executes the instruction.
  ::sigaction(signal, &g_previous_actions[static_cast<std::size_t>(signal)], nullptr);
  ::raise(signal);
}

}  // namespace

void set_last_resort_hardware(Hardware* hardware) noexcept {
  static const bool installed = [] {
    g_previous = std::set_terminate(vent_and_abort);
    return true;
  }();
  (void)installed;
  g_hardware.store(hardware);
}

void install_crash_handler(int signal) noexcept {
  if (signal <= 0 || signal >= kMaxSignal) return;
  struct sigaction current {};
  // Installed twice, it would remember itself as the previous disposition and re-raise forever.
  if (::sigaction(signal, nullptr, &current) != 0 || current.sa_handler == on_crash_signal) return;
  struct sigaction action {};
  action.sa_handler = on_crash_signal;
  sigemptyset(&action.sa_mask);
  ::sigaction(signal, &action, &g_previous_actions[static_cast<std::size_t>(signal)]);
}

}  // namespace rispa::daemon
