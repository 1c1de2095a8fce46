#pragma once
// Misbehaving clients of the command socket, for the tests that the operator's stop still gets
// through: connections that never send, a client that sends without ever reading.

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>

namespace rispa::testing {

class RawConnection {
 public:
  explicit RawConnection(const std::string& path) : fd_(::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0)) {
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::strncpy(address.sun_path, path.c_str(), sizeof(address.sun_path) - 1);
    if (fd_ < 0 || ::connect(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
      throw std::runtime_error("cannot connect to " + path);
    }
  }
  ~RawConnection() { ::close(fd_); }
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;
  [[nodiscard]] int fd() const noexcept { return fd_; }

  // Sends `line` + '\n' without blocking for ever (false: the server stopped taking it).
  bool send_line(const std::string& line) {
    const std::string out = line + '\n';
    return ::send(fd_, out.data(), out.size(), MSG_NOSIGNAL) == static_cast<ssize_t>(out.size());
  }

  // Sends `{"cmd":"status"}` lines without reading a reply, until `bytes` are sent or the server
  // has taken nothing for `stall`. Returns the bytes sent.
  std::size_t flood(std::size_t bytes, std::chrono::milliseconds stall = std::chrono::milliseconds(300)) {
    const std::string request = "{\"cmd\":\"status\"}\n";
    std::string chunk;
    while (chunk.size() < 64 * 1024) chunk += request;
    std::size_t sent = 0;
    auto last_progress = std::chrono::steady_clock::now();
    while (sent < bytes && std::chrono::steady_clock::now() - last_progress < stall) {
      const std::size_t offset = sent % request.size();  // keep whole lines across partial sends
      const ssize_t n =
          ::send(fd_, chunk.data() + offset, chunk.size() - offset, MSG_NOSIGNAL | MSG_DONTWAIT);
      if (n > 0) {
        sent += static_cast<std::size_t>(n);
        last_progress = std::chrono::steady_clock::now();
      } else if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
        break;
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    }
    return sent;
  }

  // True once the server has closed the connection (reads to its end, discarding replies).
  bool closed_by_server_within(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    char buffer[65536];
    for (;;) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return false;
      pollfd pfd{fd_, POLLIN, 0};
      if (::poll(&pfd, 1, static_cast<int>(left.count())) <= 0) continue;
      const ssize_t n = ::recv(fd_, buffer, sizeof(buffer), MSG_DONTWAIT);
      if (n == 0 || (n < 0 && errno == ECONNRESET)) return true;
    }
  }

 private:
  int fd_;
};

}  // namespace rispa::testing
