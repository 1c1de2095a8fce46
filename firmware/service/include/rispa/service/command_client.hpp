#pragma once
// Blocking client of the command socket (rispactl, tests): one JSON line out, one JSON line back.

#include <chrono>
#include <nlohmann/json.hpp>
#include <string>

namespace rispa::service {

class CommandClient {
 public:
  // Connects (throws std::system_error naming the path, e.g. ENOENT / ECONNREFUSED / EACCES).
  explicit CommandClient(const std::string& socket_path,
                         std::chrono::milliseconds timeout = std::chrono::milliseconds(5000));
  ~CommandClient();
  CommandClient(const CommandClient&) = delete;
  CommandClient& operator=(const CommandClient&) = delete;
  CommandClient(CommandClient&&) = delete;
  CommandClient& operator=(CommandClient&&) = delete;

  // Sends the request and waits for the reply line (throws std::runtime_error on timeout, a closed
  // connection or a reply that is not JSON).
  nlohmann::json request(const nlohmann::json& request);
  // Same with a raw line (no '\n'), for tests of malformed input; returns the raw reply line.
  std::string request_line(const std::string& line);
  // The next reply line, when one line carried several requests.
  std::string read_reply_line();

 private:
  int fd_ = -1;
  std::chrono::milliseconds timeout_;
  std::string buffer_;
};

}  // namespace rispa::service
