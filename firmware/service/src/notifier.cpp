#include "rispa/service/notifier.hpp"

#include <systemd/sd-daemon.h>

#include <algorithm>

namespace rispa::service {

Notifier::Notifier() {
  uint64_t watchdog_usec = 0;
  // > 0 only when WatchdogSec= is set and WATCHDOG_PID (if present) is this process.
  if (sd_watchdog_enabled(0, &watchdog_usec) > 0) {
    // Kick at half the timeout, as sd_watchdog_enabled(3) recommends: one late kick is not fatal.
    watchdog_interval_ns_ = static_cast<int64_t>(watchdog_usec) * 1000 / 2;
  }
}

bool Notifier::ready() noexcept { return sd_notify(0, "READY=1") > 0; }

bool Notifier::stopping() noexcept { return sd_notify(0, "STOPPING=1") > 0; }

bool Notifier::status(const std::string& text) {
  std::string message = "STATUS=" + text;
  // A newline would start a new assignment in the datagram.
  std::replace(message.begin(), message.end(), '\n', ' ');
  return sd_notify(0, message.c_str()) > 0;
}

bool Notifier::kick_watchdog(int64_t now_ns) noexcept {
  if (watchdog_interval_ns_ <= 0) return false;
  const uint64_t kicks = kicks_.load(std::memory_order_relaxed);
  if (kicks > 0 && now_ns - last_kick_ns_ < watchdog_interval_ns_) return false;
  last_kick_ns_ = now_ns;
  kicks_.store(kicks + 1, std::memory_order_relaxed);
  return sd_notify(0, "WATCHDOG=1") > 0;
}

}  // namespace rispa::service
