#pragma once
// sd_notify for the daemon: READY=1 after self-test, STATUS=..., STOPPING=1 and the watchdog.
// Outside systemd (no NOTIFY_SOCKET) every call is a harmless no-op returning false.
//
// Watchdog: the daemon calls kick_watchdog(now) from its loop only while the loop is healthy; the
// notifier sends WATCHDOG=1 at most once per half of WatchdogSec (from sd_watchdog_enabled, read
// once at construction), so a stalled or unhealthy loop lets systemd restart the service.
// kick_watchdog is noexcept, allocation-free and never blocks: it sends on a socket opened once at
// construction with MSG_DONTWAIT (sd_notify opens a blocking socket per call, and a full datagram
// queue would stall the control thread); a kick that cannot be queued is counted as failed.

#include <sys/socket.h>
#include <sys/un.h>

#include <atomic>
#include <cstdint>
#include <string>

namespace rispa::service {

class Notifier {
 public:
  Notifier();
  ~Notifier();
  Notifier(const Notifier&) = delete;
  Notifier& operator=(const Notifier&) = delete;
  Notifier(Notifier&&) = delete;
  Notifier& operator=(Notifier&&) = delete;

  // True when the message reached the notification socket.
  static bool ready() noexcept;  // READY=1
  static bool status(
      const std::string& text);     // STATUS=<text> (newlines become spaces); not for the RT thread
  static bool stopping() noexcept;  // STOPPING=1

  [[nodiscard]] bool watchdog_enabled() const noexcept { return watchdog_interval_ns_ > 0; }
  // Half of WatchdogSec in ns, 0 when the watchdog is off.
  [[nodiscard]] int64_t watchdog_interval_ns() const noexcept { return watchdog_interval_ns_; }
  // Sends WATCHDOG=1 if the watchdog is on and an interval has passed since the last kick
  // (the first call always sends). now_ns: CLOCK_MONOTONIC. True when a kick was sent.
  bool kick_watchdog(int64_t now_ns) noexcept;
  [[nodiscard]] uint64_t watchdog_kicks() const noexcept { return kicks_.load(std::memory_order_relaxed); }

 private:
  void open_watchdog_socket() noexcept;

  int64_t watchdog_interval_ns_ = 0;
  int watchdog_fd_ = -1;
  sockaddr_un watchdog_address_{};
  socklen_t watchdog_address_size_ = 0;
  int64_t last_kick_ns_ = 0;
  std::atomic<uint64_t> kicks_{0};  // read by status queries on other threads
};

}  // namespace rispa::service
