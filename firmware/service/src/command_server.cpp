#include "rispa/service/command_server.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>

namespace rispa::service {

struct CommandServer::Client {
  int fd = -1;
  std::string in;
  std::string out;
  bool close_after_write = false;  // oversized request: say why, then hang up
};

namespace {

[[noreturn]] void throw_errno(const std::string& what) {
  throw std::system_error(errno, std::generic_category(), what);
}

sockaddr_un socket_address(const std::string& path) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof(address.sun_path)) {
    throw std::runtime_error("command socket path '" + path + "' is empty or too long");
  }
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  return address;
}

// A socket file left by a crashed rispad is removed; one with a live listener, or anything that
// is not a socket, is never touched.
void remove_stale_socket(const std::string& path, const sockaddr_un& address) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) return;
    throw_errno("command socket " + path);
  }
  if (!S_ISSOCK(st.st_mode)) throw std::runtime_error("command socket " + path + " exists and is not a socket");
  const int probe = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (probe < 0) throw_errno("socket");
  const bool live = ::connect(probe, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) == 0;
  const int connect_error = errno;
  ::close(probe);
  if (live) throw std::runtime_error("command socket " + path + " is in use (is another rispad running?)");
  if (connect_error != ECONNREFUSED) {
    throw std::system_error(connect_error, std::generic_category(), "command socket " + path);
  }
  if (::unlink(path.c_str()) != 0) throw_errno("removing stale command socket " + path);
}

std::string parent_directory(const std::string& path) {
  const auto slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

}  // namespace

nlohmann::json error_reply(const std::string& message) { return {{"ok", false}, {"error", message}}; }

CommandServer::CommandServer(CommandServerOptions options, CommandHandler& handler)
    : options_(std::move(options)), handler_(handler) {
  const sockaddr_un address = socket_address(options_.socket_path);
  const std::string parent = parent_directory(options_.socket_path);
  struct stat st {};
  if (::stat(parent.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    throw std::runtime_error("command socket directory " + parent + " does not exist");
  }
  remove_stale_socket(options_.socket_path, address);

  listen_fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (listen_fd_ < 0) throw_errno("socket");
  wake_fd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  try {
    if (wake_fd_ < 0) throw_errno("eventfd");
    if (::bind(listen_fd_, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
      throw_errno("bind " + options_.socket_path);
    }
    // Permissions are set before listen(): no client can connect while the file is still looser.
    if (::chmod(options_.socket_path.c_str(), options_.mode) != 0) throw_errno("chmod " + options_.socket_path);
    if (::listen(listen_fd_, 16) != 0) throw_errno("listen " + options_.socket_path);
  } catch (...) {
    ::close(listen_fd_);
    if (wake_fd_ >= 0) ::close(wake_fd_);
    ::unlink(options_.socket_path.c_str());
    throw;
  }
  thread_ = std::thread([this] { run(); });
}

CommandServer::~CommandServer() { stop(); }

void CommandServer::stop() {
  if (!thread_.joinable()) return;
  const uint64_t one = 1;
  if (::write(wake_fd_, &one, sizeof(one)) < 0) {
    // An eventfd write only fails if the counter would overflow: poll() wakes up anyway.
  }
  thread_.join();
  for (auto& client : clients_) ::close(client.fd);
  clients_.clear();
  ::close(listen_fd_);
  ::close(wake_fd_);
  ::unlink(options_.socket_path.c_str());
}

void CommandServer::run() {
  std::vector<pollfd> fds;
  for (;;) {
    fds.clear();
    fds.push_back({wake_fd_, POLLIN, 0});
    fds.push_back({listen_fd_, POLLIN, 0});
    for (const auto& client : clients_) {
      // A client being hung up on (oversized request) is only written to, no longer read.
      const int wanted = client.close_after_write ? POLLOUT : (client.out.empty() ? POLLIN : POLLIN | POLLOUT);
      const auto events = static_cast<short>(wanted);
      fds.push_back({client.fd, events, 0});
    }
    if (::poll(fds.data(), fds.size(), -1) < 0) {
      if (errno == EINTR) continue;
      return;  // only EFAULT/EINVAL/ENOMEM: nothing left to serve with
    }
    if (fds[0].revents != 0) return;
    // Clients first (indices match clients_ as polled), then new connections.
    std::vector<Client> kept;
    kept.reserve(clients_.size());
    for (std::size_t i = 0; i < clients_.size(); ++i) {
      Client& client = clients_[i];
      const short revents = fds[i + 2].revents;
      bool keep = true;
      if ((revents & (POLLIN | POLLHUP | POLLERR)) != 0) keep = read_client(client);
      if (keep && (revents & POLLOUT) != 0) keep = write_client(client);
      if (keep) {
        kept.push_back(std::move(client));
      } else {
        ::close(client.fd);
      }
    }
    clients_ = std::move(kept);
    if ((fds[1].revents & POLLIN) != 0) accept_clients();
  }
}

void CommandServer::accept_clients() {
  for (;;) {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
    if (fd < 0) return;  // EAGAIN: none left (other errors concern that one connection only)
    if (clients_.size() >= options_.max_clients) {
      const std::string line = error_reply("too many clients").dump() + '\n';
      (void)!::send(fd, line.data(), line.size(), MSG_NOSIGNAL);
      ::close(fd);
      continue;
    }
    clients_.push_back(Client{fd, {}, {}, false});
  }
}

bool CommandServer::read_client(Client& client) {
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::recv(client.fd, buffer, sizeof(buffer), 0);
    if (n == 0) return false;  // peer closed
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) break;
      if (errno == EINTR) continue;
      return false;
    }
    client.in.append(buffer, static_cast<std::size_t>(n));
    std::size_t start = 0;
    for (auto end = client.in.find('\n'); end != std::string::npos; end = client.in.find('\n', start)) {
      if (end - start > options_.max_request_bytes) {
        client.in.clear();
        start = 0;
        client.out += error_reply("request too long").dump() + '\n';
        client.close_after_write = true;
        break;
      }
      client.out += reply_line(client.in.substr(start, end - start)) + '\n';
      start = end + 1;
    }
    client.in.erase(0, start);
    if (client.close_after_write) break;
    // No newline within the limit: it will never be a valid request, so stop buffering now.
    if (client.in.size() > options_.max_request_bytes) {
      client.in.clear();
      client.out += error_reply("request too long (limit " + std::to_string(options_.max_request_bytes) +
                                " bytes)").dump() + '\n';
      client.close_after_write = true;
      break;
    }
  }
  return write_client(client);
}

bool CommandServer::write_client(Client& client) {
  while (!client.out.empty()) {
    const ssize_t n = ::send(client.fd, client.out.data(), client.out.size(), MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) return true;  // POLLOUT will resume
      if (errno == EINTR) continue;
      return false;
    }
    client.out.erase(0, static_cast<std::size_t>(n));
  }
  return !client.close_after_write;
}

std::string CommandServer::reply_line(const std::string& line) {
  served_.fetch_add(1, std::memory_order_relaxed);
  nlohmann::json request = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (request.is_discarded()) return error_reply("request is not valid JSON").dump();
  if (!request.is_object()) return error_reply("request must be a JSON object").dump();
  const auto cmd = request.find("cmd");
  if (cmd == request.end() || !cmd->is_string()) return error_reply("request needs a string \"cmd\"").dump();
  const std::string name = cmd->get<std::string>();
  if (std::find(options_.commands.begin(), options_.commands.end(), name) == options_.commands.end()) {
    return error_reply("unknown command '" + name + "'").dump();
  }
  try {
    nlohmann::json reply = handler_.handle(name, request);
    if (!reply.is_object()) return error_reply("internal error: handler reply is not an object").dump();
    if (!reply.contains("ok")) reply["ok"] = true;
    // Replacing invalid UTF-8 keeps one bad string from the handler from failing the reply.
    return reply.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  } catch (const std::exception& error) {
    return error_reply(error.what()).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  } catch (...) {
    return error_reply("internal error").dump();
  }
}

}  // namespace rispa::service
