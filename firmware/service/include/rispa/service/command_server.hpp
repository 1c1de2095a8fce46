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
// Nothing a client does can keep the server from answering another (the operator's `stop`):
//   - a command that takes time (building a program) runs on the server's worker thread, one at a
//     time in arrival order, and its reply is sent when it is done; on that connection further
//     requests wait for it (replies keep request order), other connections are served meanwhile;
//   - a client with more than max_output_bytes of replies it has not read is not read from any
//     more (back-pressure: its own writes block), so its replies cannot grow without bound;
//   - a command answered with CommandResult::handing_over takes the connection out of the server
//     (what the client sent after it is discarded): a subscriber never counts against max_clients;
//   - a client that neither sends a request nor takes its replies for idle_timeout is closed;
//   - with max_clients connected, a new connection takes one of reserve_clients reserve slots:
//     it may send one of reserve_commands (status, stop, disarm) within reserve_timeout, gets the
//     reply and is closed. Only with every reserve slot taken as well is it refused
//     ("too many clients"); a reserve slot frees itself within reserve_timeout.
//
// The socket file is created with `mode` (default 0660) before listen(), so nobody can connect
// through looser permissions; a stale socket file (nobody listening) is removed, but a live one
// (another rispad) or a non-socket file at the path is an error. The parent directory must exist
// (systemd's RuntimeDirectory=rispa creates /run/rispa).

#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace rispa::service {

// What CommandHandler::handle returns: the reply now, or the work that produces it later.
struct CommandResult {
  // Implicit, like the JSON object itself: most commands answer at once (`return {{"ok", true}};`).
  CommandResult(nlohmann::json now) : reply(std::move(now)) {}  // NOLINT(google-explicit-constructor)
  CommandResult(nlohmann::json::initializer_list_t now)
      : reply(now) {}  // NOLINT(google-explicit-constructor)
  // `work` runs on the server's worker thread; its result (or its exception) is the reply.
  [[nodiscard]] static CommandResult later(std::function<nlohmann::json()> work) {
    CommandResult result(nlohmann::json{});
    result.work = std::move(work);
    return result;
  }
  // The connection leaves the server: once the replies before it are sent, `take` gets the socket
  // (and owns it from then on; it sends its own reply). A subscription streams on it (subscriptions.hpp).
  [[nodiscard]] static CommandResult handing_over(std::function<void(int fd)> take) {
    CommandResult result(nlohmann::json{});
    result.handover = std::move(take);
    return result;
  }

  nlohmann::json reply;
  std::function<nlohmann::json()> work;
  std::function<void(int fd)> handover;
};

class CommandHandler {
 public:
  virtual ~CommandHandler() = default;
  // Runs on the server thread and must not block: anything slow goes into CommandResult::later
  // (the handler keeps what the worker thread and the server thread share safe). Throw to answer
  // {"ok":false,"error":what()}.
  virtual CommandResult handle(const std::string& cmd, const nlohmann::json& request) = 0;
};

inline const std::vector<std::string>& default_commands() {
  static const std::vector<std::string> commands{"status",  "stats",    "arm",  "disarm",
                                                 "program", "stream",   "stop", "reset",
                                                 "inject",  "protocol", "mark", "calibrate"};
  return commands;
}

struct CommandServerOptions {
  std::string socket_path;  // e.g. /run/rispa/rispad.sock
  std::vector<std::string> commands = default_commands();
  std::size_t max_request_bytes = std::size_t{64} * 1024;  // per line, without the '\n'
  // Unread replies beyond this: that client is not read.
  std::size_t max_output_bytes = std::size_t{256} * 1024;
  std::size_t max_clients = 16;
  std::chrono::milliseconds idle_timeout{60000};  // no request and no reply taken for this long: closed
  std::size_t reserve_clients = 4;                // slots beyond max_clients for reserve_commands
  std::vector<std::string> reserve_commands{"status", "stop", "disarm"};
  std::chrono::milliseconds reserve_timeout{2000};  // a reserve connection's request must arrive within
  mode_t mode = 0660;
};

class CommandServer {
 public:
  // Binds and listens (throws std::system_error / std::runtime_error with the path), then starts
  // the threads. `handler` must outlive the server.
  CommandServer(CommandServerOptions options, CommandHandler& handler);
  ~CommandServer();  // stop()
  CommandServer(const CommandServer&) = delete;
  CommandServer& operator=(const CommandServer&) = delete;
  CommandServer(CommandServer&&) = delete;
  CommandServer& operator=(CommandServer&&) = delete;

  // Closes every connection, joins the threads (work in progress finishes, queued work is dropped)
  // and removes the socket file. Idempotent.
  void stop();
  [[nodiscard]] const std::string& path() const noexcept { return options_.socket_path; }
  [[nodiscard]] uint64_t requests_served() const noexcept { return served_.load(std::memory_order_relaxed); }

 private:
  using Clock = std::chrono::steady_clock;
  struct Client;
  struct Job {
    uint64_t client_id = 0;
    std::function<nlohmann::json()> work;
  };
  void run();
  void run_worker();
  void accept_clients();
  bool read_client(Client& client);   // false: close it
  bool write_client(Client& client);  // false: close it
  void serve(Client& client);         // answers the complete lines it has, as far as it may
  void dispatch(Client& client, const std::string& line);
  void deliver_finished_work();
  [[nodiscard]] Clock::time_point deadline_of(const Client& client) const;
  [[nodiscard]] bool wants_input(const Client& client) const;

  CommandServerOptions options_;
  CommandHandler& handler_;
  int listen_fd_ = -1;
  int wake_fd_ = -1;  // eventfd: stop() wakes poll()
  int done_fd_ = -1;  // eventfd: the worker has finished a reply
  std::vector<Client> clients_;
  uint64_t next_client_id_ = 1;
  std::atomic<uint64_t> served_{0};

  std::mutex work_mutex_;  // guards the four below
  std::condition_variable work_ready_;
  std::deque<Job> jobs_;
  std::vector<std::pair<uint64_t, std::string>> finished_;  // client id, reply line
  bool stopping_ = false;

  std::thread thread_;
  std::thread worker_;
};

// One error reply, as the server sends it.
nlohmann::json error_reply(const std::string& message);

}  // namespace rispa::service
