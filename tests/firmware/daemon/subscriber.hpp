#pragma once
// The client end of a subscription for in-process tests: a socketpair whose other end goes to the
// SubscriptionServer, read line by line with a timeout.

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace rispa::testing {

class Subscriber {
 public:
  Subscriber() {
    int fds[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds) != 0)
      throw std::runtime_error("socketpair");
    mine_ = fds[0];
    theirs_ = fds[1];
  }
  ~Subscriber() { hang_up(); }
  Subscriber(const Subscriber&) = delete;
  Subscriber& operator=(const Subscriber&) = delete;

  // The end the server takes (once).
  int give() noexcept { return std::exchange(theirs_, -1); }
  void hang_up() noexcept {
    if (mine_ >= 0) ::close(mine_);
    mine_ = -1;
  }
  // The next line as JSON; empty on timeout or end of stream.
  std::optional<nlohmann::json> next(std::chrono::milliseconds timeout = std::chrono::milliseconds(2000)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      if (const auto end = buffer_.find('\n'); end != std::string::npos) {
        auto line = nlohmann::json::parse(buffer_.substr(0, end));
        buffer_.erase(0, end + 1);
        return line;
      }
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      pollfd pfd{mine_, POLLIN, 0};
      if (left.count() <= 0 || ::poll(&pfd, 1, static_cast<int>(left.count())) <= 0) return std::nullopt;
      char chunk[4096];
      const ssize_t n = ::recv(mine_, chunk, sizeof(chunk), 0);
      if (n <= 0) return std::nullopt;
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }
  // The next sample line (status lines are skipped).
  std::optional<nlohmann::json> next_sample(
      std::chrono::milliseconds timeout = std::chrono::milliseconds(2000)) {
    for (;;) {
      auto line = next(timeout);
      if (!line || line->value("type", "") == "sample") return line;
    }
  }
  // Whether the server closed its end (within `timeout`).
  bool closed(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd pfd{mine_, POLLIN, 0};
      if (::poll(&pfd, 1, 50) > 0) {
        char chunk[65536];
        if (::recv(mine_, chunk, sizeof(chunk), 0) == 0) return true;
      }
    }
    return false;
  }

 private:
  int mine_ = -1;
  int theirs_ = -1;
  std::string buffer_;
};

}  // namespace rispa::testing
