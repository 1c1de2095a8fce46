#include "rispa/service/notifier.hpp"

#include <systemd/sd-daemon.h>
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <string_view>

namespace rispa::service {

Notifier::Notifier() {
  uint64_t watchdog_usec = 0;
  // > 0 only when WatchdogSec= is set and WATCHDOG_PID (if present) is this process.
  if (sd_watchdog_enabled(0, &watchdog_usec) > 0) {
    // Kick at half the timeout, as sd_watchdog_enabled(3) recommends: one late kick is not fatal.
    watchdog_interval_ns_ = static_cast<int64_t>(watchdog_usec) * 1000 / 2;
    open_watchdog_socket();
  }
}

Notifier::~Notifier() {
  if (watchdog_fd_ >= 0) ::close(watchdog_fd_);
}

// NOTIFY_SOCKET is a path, or an abstract name written with a leading '@' (sd_notify(3)).
void Notifier::open_watchdog_socket() noexcept {
  const char* path = std::getenv("NOTIFY_SOCKET");
  if (path == nullptr || path[0] == '\0') return;
  const std::size_t length = std::strlen(path);
  if (length >= sizeof(watchdog_address_.sun_path)) return;
  watchdog_address_.sun_family = AF_UNIX;
  std::memcpy(watchdog_address_.sun_path, path, length);
  if (path[0] == '@') watchdog_address_.sun_path[0] = '\0';
  watchdog_address_size_ = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + length);
  watchdog_fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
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
  if (watchdog_fd_ < 0) return false;
  static constexpr std::string_view kMessage = "WATCHDOG=1";
  const auto* address = reinterpret_cast<const sockaddr*>(&watchdog_address_);
  return ::sendto(watchdog_fd_, kMessage.data(), kMessage.size(), MSG_DONTWAIT | MSG_NOSIGNAL, address,
                  watchdog_address_size_) == static_cast<ssize_t>(kMessage.size());
}

}  // namespace rispa::service
