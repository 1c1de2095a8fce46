#include "rispa/daemon/safety_hooks.hpp"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "rispa/service/periodic_clock.hpp"

namespace rispa::daemon {
namespace {

std::atomic<Hardware*> g_hardware{nullptr};
std::terminate_handler g_previous = nullptr;

[[noreturn]] void vent_and_abort() noexcept {
  if (Hardware* hardware = g_hardware.exchange(nullptr)) {
    hardware->vent_now(std::chrono::nanoseconds{service::monotonic_now_ns()});
    std::fputs("rispad: terminate: all channels vented, valve_enable low\n", stderr);
  }
  if (g_previous != nullptr) g_previous();
  std::abort();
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

}  // namespace rispa::daemon
