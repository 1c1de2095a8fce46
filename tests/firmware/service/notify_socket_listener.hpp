#pragma once
// Test stand-in for systemd's notification socket: a AF_UNIX datagram socket in a fresh temp
// directory that collects what sd_notify sends (READY=1, WATCHDOG=1, STATUS=..., STOPPING=1).
//
//   NotifySocketListener listener;
//   listener.export_environment(2'000'000);          // this process: NOTIFY_SOCKET, WATCHDOG_USEC/PID
//   // or, for a child process: for (auto& kv : listener.environment(2'000'000)) ...
//   REQUIRE(listener.wait_for("READY=1", std::chrono::seconds(2)));
//
// Header-only (interface target rispa_notify_listener) so the daemon's tests can include it.

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace rispa::testing {

class NotifySocketListener {
 public:
  NotifySocketListener() {
    char dir_template[] = "/tmp/rispa-notify-XXXXXX";
    if (::mkdtemp(dir_template) == nullptr)
      throw std::system_error(errno, std::generic_category(), "mkdtemp");
    dir_ = dir_template;
    path_ = dir_ + "/notify.sock";
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw std::system_error(errno, std::generic_category(), "socket");
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::strncpy(address.sun_path, path_.c_str(), sizeof(address.sun_path) - 1);
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
      const int error = errno;
      ::close(fd_);
      throw std::system_error(error, std::generic_category(), "bind " + path_);
    }
  }
  ~NotifySocketListener() {
    ::close(fd_);
    ::unlink(path_.c_str());
    ::rmdir(dir_.c_str());
  }
  NotifySocketListener(const NotifySocketListener&) = delete;
  NotifySocketListener& operator=(const NotifySocketListener&) = delete;

  [[nodiscard]] const std::string& path() const noexcept { return path_; }

  // "NOTIFY_SOCKET=<path>" and, when watchdog_usec > 0, "WATCHDOG_USEC=<n>" (no WATCHDOG_PID, so
  // sd_watchdog_enabled accepts it in whichever process gets the environment).
  [[nodiscard]] std::vector<std::string> environment(uint64_t watchdog_usec = 0) const {
    std::vector<std::string> env{"NOTIFY_SOCKET=" + path_};
    if (watchdog_usec > 0) env.push_back("WATCHDOG_USEC=" + std::to_string(watchdog_usec));
    return env;
  }
  // Sets the variables in this process (WATCHDOG_PID = this pid), or clears the watchdog ones.
  void export_environment(uint64_t watchdog_usec = 0) const {
    ::setenv("NOTIFY_SOCKET", path_.c_str(), 1);
    if (watchdog_usec > 0) {
      ::setenv("WATCHDOG_USEC", std::to_string(watchdog_usec).c_str(), 1);
      ::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
    } else {
      ::unsetenv("WATCHDOG_USEC");
      ::unsetenv("WATCHDOG_PID");
    }
  }

  // One datagram (a message may hold several newline-separated assignments), or nothing on timeout.
  std::optional<std::string> receive(std::chrono::milliseconds timeout) {
    pollfd pfd{fd_, POLLIN, 0};
    const int ready = ::poll(&pfd, 1, static_cast<int>(timeout.count()));
    if (ready <= 0) return std::nullopt;
    char buffer[4096];
    const ssize_t n = ::recv(fd_, buffer, sizeof(buffer), 0);
    if (n < 0) return std::nullopt;
    std::string message(buffer, static_cast<std::size_t>(n));
    received_.push_back(message);
    return message;
  }

  // Receives until a datagram contains the line `assignment` (e.g. "READY=1") or the timeout ends.
  bool wait_for(std::string_view assignment, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() < 0) return false;
      const auto message = receive(left);
      if (!message) return false;
      if (contains(*message, assignment)) return true;
    }
  }

  // How many datagrams received so far (by receive/wait_for/drain) contain `assignment`.
  [[nodiscard]] std::size_t count(std::string_view assignment) const {
    std::size_t n = 0;
    for (const auto& message : received_) n += contains(message, assignment) ? 1U : 0U;
    return n;
  }
  // Receives whatever arrives within `quiet` of the previous datagram.
  void drain(std::chrono::milliseconds quiet) {
    while (receive(quiet)) {
    }
  }
  [[nodiscard]] const std::vector<std::string>& received() const noexcept { return received_; }

 private:
  static bool contains(const std::string& message, std::string_view assignment) {
    std::size_t start = 0;
    while (start <= message.size()) {
      const std::size_t end = std::min(message.find('\n', start), message.size());
      if (std::string_view(message).substr(start, end - start) == assignment) return true;
      start = end + 1;
    }
    return false;
  }

  std::string dir_;
  std::string path_;
  int fd_ = -1;
  std::vector<std::string> received_;
};

}  // namespace rispa::testing
