#include "rispa/service/command_server.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <new>
#include <stdexcept>
#include <system_error>

namespace rispa::service {

struct CommandServer::Client {
  int fd = -1;
  uint64_t id = 0;
  bool reserve = false;  // taken beyond max_clients: reserve_commands only, one reply
  std::string in;
  std::string out;
  bool awaiting = false;   // its reply is being worked out on the worker thread
  bool closing = false;    // send `out`, then hang up (oversized request, reserve reply)
  bool peer_done = false;  // the peer shut down its sending side: answer what it sent, then close
  std::function<void(int fd)> handover;                 // once `out` is sent, the socket goes to it
  std::chrono::steady_clock::time_point last_activity;  // a request received or a reply taken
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
  if (!S_ISSOCK(st.st_mode))
    throw std::runtime_error("command socket " + path + " exists and is not a socket");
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

// Invalid UTF-8 (a name cut short, a handler's string) is replaced rather than failing the reply.
std::string line_of(const nlohmann::json& reply) {
  return reply.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + '\n';
}

// A reply from the handler's result, or the error it threw: the messages of our own exceptions,
// never a library's (nlohmann's "[json.exception.type_error.302] ..." says nothing to an operator).
template <typename Produce>
nlohmann::json checked_reply(Produce&& produce) {
  try {
    nlohmann::json reply = produce();
    if (!reply.is_object()) return error_reply("internal error: handler reply is not an object");
    if (!reply.contains("ok")) reply["ok"] = true;
    return reply;
  } catch (const nlohmann::json::exception&) {
    return error_reply("a value in the request has the wrong type");
  } catch (const std::bad_alloc&) {
    return error_reply("out of memory");
  } catch (const std::logic_error&) {
    return error_reply("internal error");
  } catch (const std::exception& error) {
    return error_reply(error.what());
  } catch (...) {
    return error_reply("internal error");
  }
}

// A command name quoted in a reply, bounded (the request may be 64 KiB of name).
std::string quoted_name(const std::string& name) {
  constexpr std::size_t kMaxBytes = 32;
  return "'" + (name.size() <= kMaxBytes ? name : name.substr(0, kMaxBytes) + "...") + "'";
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
  done_fd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  try {
    if (wake_fd_ < 0 || done_fd_ < 0) throw_errno("eventfd");
    if (::bind(listen_fd_, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
      throw_errno("bind " + options_.socket_path);
    }
    // Permissions are set before listen(): no client can connect while the file is still looser.
    if (::chmod(options_.socket_path.c_str(), options_.mode) != 0)
      throw_errno("chmod " + options_.socket_path);
    if (::listen(listen_fd_, 16) != 0) throw_errno("listen " + options_.socket_path);
  } catch (...) {
    ::close(listen_fd_);
    if (wake_fd_ >= 0) ::close(wake_fd_);
    if (done_fd_ >= 0) ::close(done_fd_);
    ::unlink(options_.socket_path.c_str());
    throw;
  }
  worker_ = std::thread([this] { run_worker(); });
  thread_ = std::thread([this] { run(); });
}

CommandServer::~CommandServer() { stop(); }

void CommandServer::stop() {
  if (!thread_.joinable()) return;
  {
    const std::lock_guard lock(work_mutex_);
    stopping_ = true;
    jobs_.clear();
  }
  work_ready_.notify_all();
  const uint64_t one = 1;
  if (::write(wake_fd_, &one, sizeof(one)) < 0) {
    // An eventfd write only fails if the counter would overflow: poll() wakes up anyway.
  }
  thread_.join();
  worker_.join();
  for (auto& client : clients_) ::close(client.fd);
  clients_.clear();
  ::close(listen_fd_);
  ::close(wake_fd_);
  ::close(done_fd_);
  ::unlink(options_.socket_path.c_str());
}

void CommandServer::run_worker() {
  for (;;) {
    Job job;
    {
      std::unique_lock lock(work_mutex_);
      work_ready_.wait(lock, [this] { return stopping_ || !jobs_.empty(); });
      if (stopping_) return;
      job = std::move(jobs_.front());
      jobs_.pop_front();
    }
    std::string line = line_of(checked_reply(job.work));
    {
      const std::lock_guard lock(work_mutex_);
      finished_.emplace_back(job.client_id, std::move(line));
    }
    const uint64_t one = 1;
    if (::write(done_fd_, &one, sizeof(one)) < 0) {
      // Only on counter overflow: the server thread is woken already.
    }
  }
}

CommandServer::Clock::time_point CommandServer::deadline_of(const Client& client) const {
  return client.last_activity + (client.reserve ? options_.reserve_timeout : options_.idle_timeout);
}

bool CommandServer::wants_input(const Client& client) const {
  return !client.closing && !client.peer_done && !client.awaiting && !client.handover &&
         client.out.size() < options_.max_output_bytes && client.in.find('\n') == std::string::npos;
}

void CommandServer::run() {
  std::vector<pollfd> fds;
  for (;;) {
    fds.clear();
    fds.push_back({wake_fd_, POLLIN, 0});
    fds.push_back({done_fd_, POLLIN, 0});
    fds.push_back({listen_fd_, POLLIN, 0});
    constexpr std::size_t kFirstClient = 3;
    auto next_deadline = Clock::time_point::max();
    for (const auto& client : clients_) {
      int wanted = wants_input(client) ? POLLIN : 0;
      if (!client.out.empty()) wanted |= POLLOUT;
      // Nothing wanted (its reply is being worked out, or it is over the output cap): not polled at
      // all, or a peer that hung up would wake poll() with POLLHUP again and again.
      fds.push_back({wanted != 0 ? client.fd : -1, static_cast<short>(wanted), 0});
      if (!client.awaiting) next_deadline = std::min(next_deadline, deadline_of(client));
    }
    int timeout_ms = -1;
    if (next_deadline != Clock::time_point::max()) {
      const auto left = std::chrono::ceil<std::chrono::milliseconds>(next_deadline - Clock::now());
      timeout_ms = static_cast<int>(std::clamp<std::chrono::milliseconds::rep>(left.count(), 0, 60000));
    }
    if (::poll(fds.data(), fds.size(), timeout_ms) < 0) {
      if (errno == EINTR) continue;
      return;  // only EFAULT/EINVAL/ENOMEM: nothing left to serve with
    }
    if (fds[0].revents != 0) return;
    if (fds[1].revents != 0) deliver_finished_work();
    // Clients first (indices match clients_ as polled), then new connections.
    const auto now = Clock::now();
    std::vector<Client> kept;
    kept.reserve(clients_.size());
    for (std::size_t i = 0; i < clients_.size(); ++i) {
      Client& client = clients_[i];
      const short revents = fds[i + kFirstClient].revents;
      bool keep = true;
      if ((revents & (POLLIN | POLLHUP | POLLERR)) != 0 && wants_input(client)) keep = read_client(client);
      if (keep && (revents & POLLOUT) != 0) keep = write_client(client);
      // Nothing sent and nothing taken for too long (a reply being worked out does not count).
      if (keep && !client.awaiting && now >= deadline_of(client)) keep = false;
      if (keep && client.handover && client.out.empty()) {
        try {
          client.handover(client.fd);  // not closed: it is the new owner's now
        } catch (...) {
          ::close(client.fd);  // the new owner could not take it (out of memory)
        }
        continue;
      }
      if (keep) {
        kept.push_back(std::move(client));
      } else {
        ::close(client.fd);
      }
    }
    clients_ = std::move(kept);
    if ((fds[2].revents & POLLIN) != 0) accept_clients();
  }
}

void CommandServer::deliver_finished_work() {
  uint64_t count = 0;
  [[maybe_unused]] const ssize_t drained = ::read(done_fd_, &count, sizeof(count));
  std::vector<std::pair<uint64_t, std::string>> finished;
  {
    const std::lock_guard lock(work_mutex_);
    finished.swap(finished_);
  }
  for (auto& [id, line] : finished) {
    const auto client =
        std::find_if(clients_.begin(), clients_.end(), [id = id](const Client& c) { return c.id == id; });
    if (client == clients_.end()) continue;  // it hung up meanwhile; the work has still been done
    client->out += line;
    client->awaiting = false;
    client->last_activity = Clock::now();
    serve(*client);  // its next requests, if it sent more; written when poll() says it can take them
  }
}

void CommandServer::accept_clients() {
  for (;;) {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
    if (fd < 0) return;  // EAGAIN: none left (other errors concern that one connection only)
    const auto reserve = static_cast<std::size_t>(
        std::count_if(clients_.begin(), clients_.end(), [](const Client& c) { return c.reserve; }));
    const bool full = clients_.size() - reserve >= options_.max_clients;
    if (full && reserve >= options_.reserve_clients) {
      const std::string line = line_of(error_reply("too many clients"));
      [[maybe_unused]] const ssize_t sent = ::send(fd, line.data(), line.size(), MSG_NOSIGNAL);
      ::close(fd);
      continue;
    }
    Client client;
    client.fd = fd;
    client.id = next_client_id_++;
    client.reserve = full;
    client.last_activity = Clock::now();
    clients_.push_back(std::move(client));
  }
}

bool CommandServer::read_client(Client& client) {
  std::array<char, 4096> buffer{};
  ssize_t n = 0;
  do {
    n = ::recv(client.fd, buffer.data(), buffer.size(), 0);
  } while (n < 0 && errno == EINTR);
  if (n < 0) return errno == EAGAIN || errno == EWOULDBLOCK;
  if (n == 0) {
    client.peer_done = true;  // answer what it sent; closed once that is written
  } else {
    client.in.append(buffer.data(), static_cast<std::size_t>(n));
  }
  serve(client);
  return write_client(client);
}

void CommandServer::serve(Client& client) {
  while (!client.awaiting && !client.closing && !client.handover &&
         client.out.size() < options_.max_output_bytes) {
    const auto end = client.in.find('\n');
    if (end == std::string::npos) {
      // No newline within the limit: it will never be a valid request, so stop buffering now.
      if (client.in.size() > options_.max_request_bytes) {
        client.in.clear();
        client.out += line_of(
            error_reply("request too long (limit " + std::to_string(options_.max_request_bytes) + " bytes)"));
        client.closing = true;
      }
      return;
    }
    if (end > options_.max_request_bytes) {
      client.in.clear();
      client.out += line_of(error_reply("request too long"));
      client.closing = true;
      return;
    }
    const std::string line = client.in.substr(0, end);
    client.in.erase(0, end + 1);
    client.last_activity = Clock::now();
    dispatch(client, line);
    if (client.reserve) client.closing = true;  // one reply (maybe still being worked out), then closed
  }
}

void CommandServer::dispatch(Client& client, const std::string& line) {
  served_.fetch_add(1, std::memory_order_relaxed);
  const nlohmann::json request = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
  const auto answer = [&client](const nlohmann::json& reply) { client.out += line_of(reply); };
  if (request.is_discarded()) return answer(error_reply("request is not valid JSON"));
  if (!request.is_object()) return answer(error_reply("request must be a JSON object"));
  const auto cmd = request.find("cmd");
  if (cmd == request.end() || !cmd->is_string()) return answer(error_reply("request needs a string \"cmd\""));
  const std::string name = cmd->get<std::string>();
  if (std::find(options_.commands.begin(), options_.commands.end(), name) == options_.commands.end()) {
    return answer(error_reply("unknown command " + quoted_name(name)));
  }
  if (client.reserve && std::find(options_.reserve_commands.begin(), options_.reserve_commands.end(), name) ==
                            options_.reserve_commands.end()) {
    std::string allowed;
    for (const auto& command : options_.reserve_commands) allowed += (allowed.empty() ? "" : ", ") + command;
    return answer(error_reply("too many clients: this connection may only send " + allowed));
  }
  std::function<nlohmann::json()> work;
  std::function<void(int)> handover;
  const nlohmann::json reply = checked_reply([&] {
    CommandResult result = handler_.handle(name, request);
    work = std::move(result.work);
    handover = std::move(result.handover);
    return work || handover ? nlohmann::json::object() : std::move(result.reply);
  });
  if (handover) {
    client.handover = std::move(handover);
    client.in.clear();
    return;
  }
  if (!work) return answer(reply);
  client.awaiting = true;
  {
    const std::lock_guard lock(work_mutex_);
    jobs_.push_back(Job{client.id, std::move(work)});
  }
  work_ready_.notify_one();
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
    client.last_activity = Clock::now();
  }
  // Below the output cap again: the requests it sent meanwhile.
  serve(client);
  if (!client.out.empty()) return true;
  return client.awaiting || !(client.closing || client.peer_done);
}

}  // namespace rispa::service
