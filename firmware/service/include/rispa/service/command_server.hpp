#pragma once
// Command socket: a Unix stream socket serving line-delimited JSON, one request object per line,
// one reply object per line, on its own (non-RT) thread with poll(). Several clients at once.
//
// Request: {"cmd": "<name>", ...}. The server validates it (JSON, an object, a string "cmd" that is
// one of `commands`), calls CommandHandler::handle(cmd, request) and sends the returned object,
// with "ok": true added when the handler did not set "ok". Errors become {"ok": false, "error": "..."}:
// malformed lines, unknown commands and exceptions from the handler keep the connection open;
// a request longer than max_request_bytes gets the error and the connection is closed.
//
// The socket file is created with `mode` (default 0660) before listen(), so nobody can connect
// through looser permissions; a stale socket file (nobody listening) is removed, but a live one
// (another rispad) or a non-socket file at the path is an error. The parent directory must exist
// (systemd's RuntimeDirectory=rispa creates /run/rispa).

#include <sys/types.h>

#include <atomic>
#include <cstddef>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

namespace rispa::service {

class CommandHandler {
 public:
  virtual ~CommandHandler() = default;
  // Runs on the server thread. Return the reply object; throw to answer {"ok":false,"error":what()}.
  virtual nlohmann::json handle(const std::string& cmd, const nlohmann::json& request) = 0;
};

inline const std::vector<std::string>& default_commands() {
  static const std::vector<std::string> commands{"status", "stats", "arm", "disarm",
                                                 "program", "stream", "stop", "reset",
                                                 "inject"};
  return commands;
}

struct CommandServerOptions {
  std::string socket_path;                          // e.g. /run/rispa/rispad.sock
  std::vector<std::string> commands = default_commands();
  std::size_t max_request_bytes = 64 * 1024;        // per line, without the '\n'
  std::size_t max_clients = 16;                     // further connections get an error and are closed
  mode_t mode = 0660;
};

class CommandServer {
 public:
  // Binds and listens (throws std::system_error / std::runtime_error with the path), then starts
  // the thread. `handler` must outlive the server.
  CommandServer(CommandServerOptions options, CommandHandler& handler);
  ~CommandServer();  // stop()
  CommandServer(const CommandServer&) = delete;
  CommandServer& operator=(const CommandServer&) = delete;

  // Closes every connection, joins the thread and removes the socket file. Idempotent.
  void stop();
  [[nodiscard]] const std::string& path() const noexcept { return options_.socket_path; }
  [[nodiscard]] uint64_t requests_served() const noexcept { return served_.load(std::memory_order_relaxed); }

 private:
  struct Client;
  void run();
  void accept_clients();
  bool read_client(Client& client);   // false: close it
  bool write_client(Client& client);  // false: close it
  std::string reply_line(const std::string& line);

  CommandServerOptions options_;
  CommandHandler& handler_;
  int listen_fd_ = -1;
  int wake_fd_ = -1;  // eventfd: stop() wakes poll()
  std::vector<Client> clients_;
  std::atomic<uint64_t> served_{0};
  std::thread thread_;
};

// One error reply, as the server sends it.
nlohmann::json error_reply(const std::string& message);

}  // namespace rispa::service
