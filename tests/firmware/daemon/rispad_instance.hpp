#pragma once
// A rispad child process on config/sim.toml (real time, its program armed at start) with its own
// socket in a scratch directory, and a client connected to it.

#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "process.hpp"
#include "rispa/service/command_client.hpp"

namespace rispa::testing {

class RispadInstance {
 public:
  // `name` names the socket and the captured output; `extra_args` follow --config and --socket; `config`
  // replaces config/sim.toml.
  RispadInstance(const ScratchDir& scratch, const std::string& name,
                 const std::vector<std::string>& extra_args = {}, const std::vector<std::string>& prefix = {},
                 const std::string& config = "")
      : socket_(scratch.file(name + ".sock")),
        process_(arguments(prefix, extra_args, config), scratch.file(name)) {}

  // Connects (the socket file appears at bind(), a moment before listen(): retried; a generous
  // bound, for many sanitized instances starting at once).
  service::CommandClient& client() {
    for (int i = 0; i < 3000 && !client_; ++i) {
      try {
        if (std::filesystem::exists(socket_)) client_ = std::make_unique<service::CommandClient>(socket_);
      } catch (const std::system_error&) {
      }
      if (!client_) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    REQUIRE(client_);
    return *client_;
  }
  // A connection left unused for longer than rispad's idle timeout ([socket] idle_timeout_s, 60 s by default:
  // a test that spends a minute in rispactl and scripts on a loaded or emulated machine) has been closed by
  // rispad: such a client is reopened first.
  nlohmann::json request(const nlohmann::json& request) {
    const auto now = std::chrono::steady_clock::now();
    if (client_ && now - last_request_ > kReconnectAfterIdle) client_.reset();
    last_request_ = now;
    return client().request(request);
  }
  // Polls status until `predicate` holds (false after `timeout`); returns the last status.
  template <typename Predicate>
  nlohmann::json wait_status(Predicate predicate,
                             std::chrono::milliseconds timeout = std::chrono::milliseconds(15000)) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    nlohmann::json status;
    do {
      status = request({{"cmd", "status"}});
      if (predicate(status)) return status;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    } while (std::chrono::steady_clock::now() < end);
    return status;
  }
  nlohmann::json wait_state(const std::string& state,
                            std::chrono::milliseconds timeout = std::chrono::milliseconds(15000)) {
    return wait_status([&](const nlohmann::json& s) { return s.value("state", "") == state; }, timeout);
  }
  Process& process() noexcept { return process_; }
  [[nodiscard]] const std::string& socket() const noexcept { return socket_; }

 private:
  std::vector<std::string> arguments(const std::vector<std::string>& prefix,
                                     const std::vector<std::string>& extra, const std::string& config) const {
    std::vector<std::string> args = prefix;
    args.insert(args.end(), {RISPAD_PATH, "--config",
                             config.empty() ? std::string(RISPA_SOURCE_DIR) + "/config/sim.toml" : config,
                             "--socket", socket_});
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }

  std::string socket_;
  Process process_;
  static constexpr std::chrono::seconds kReconnectAfterIdle{50};
  std::unique_ptr<service::CommandClient> client_;
  std::chrono::steady_clock::time_point last_request_ = std::chrono::steady_clock::now();
};

}  // namespace rispa::testing
