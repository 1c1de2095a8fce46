#include "rispa/service/command_client.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>

namespace rispa::service {

CommandClient::CommandClient(const std::string& socket_path, std::chrono::milliseconds timeout)
    : timeout_(timeout) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (socket_path.empty() || socket_path.size() >= sizeof(address.sun_path)) {
    throw std::runtime_error("socket path '" + socket_path + "' is empty or too long");
  }
  std::memcpy(address.sun_path, socket_path.c_str(), socket_path.size() + 1);
  fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::system_error(errno, std::generic_category(), "socket");
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    const int error = errno;
    ::close(fd_);
    throw std::system_error(error, std::generic_category(), "connecting to " + socket_path);
  }
}

CommandClient::~CommandClient() { ::close(fd_); }

nlohmann::json CommandClient::request(const nlohmann::json& request) {
  const std::string reply = request_line(request.dump());
  nlohmann::json parsed = nlohmann::json::parse(reply, nullptr, false);
  if (parsed.is_discarded()) throw std::runtime_error("reply is not JSON: " + reply);
  return parsed;
}

std::string CommandClient::request_line(const std::string& line) {
  const std::string out = line + '\n';
  std::size_t sent = 0;
  while (sent < out.size()) {
    const ssize_t n = ::send(fd_, out.data() + sent, out.size() - sent, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      // The server may have answered and hung up already (too many clients, oversized request):
      // its reply is still in our receive buffer and says more than "Broken pipe".
      if (errno == EPIPE || errno == ECONNRESET) return read_reply_line();
      throw std::system_error(errno, std::generic_category(), "sending request");
    }
    sent += static_cast<std::size_t>(n);
  }
  return read_reply_line();
}

std::string CommandClient::read_reply_line() {
  const auto deadline = std::chrono::steady_clock::now() + timeout_;
  for (;;) {
    if (const auto end = buffer_.find('\n'); end != std::string::npos) {
      std::string line = buffer_.substr(0, end);
      buffer_.erase(0, end + 1);
      return line;
    }
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    pollfd pfd{fd_, POLLIN, 0};
    const int ready = left.count() > 0 ? ::poll(&pfd, 1, static_cast<int>(left.count())) : 0;
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) throw std::runtime_error("no reply within " + std::to_string(timeout_.count()) + " ms");
    std::array<char, 4096> chunk{};
    const ssize_t n = ::recv(fd_, chunk.data(), chunk.size(), 0);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::system_error(errno, std::generic_category(), "reading reply");
    if (n == 0) throw std::runtime_error("connection closed by rispad");
    buffer_.append(chunk.data(), static_cast<std::size_t>(n));
  }
}

}  // namespace rispa::service
