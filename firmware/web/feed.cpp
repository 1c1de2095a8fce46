#include "feed.hpp"

#include <chrono>
#include <iostream>

#include "rispa/service/command_client.hpp"

namespace rispa::web {

Feed::Feed(std::string socket_path, double rate_hz, History& history)
    : socket_path_(std::move(socket_path)), rate_hz_(rate_hz), history_(history) {
  thread_ = std::thread([this] { run(); });
}

Feed::~Feed() {
  stopping_.store(true);
  thread_.join();
}

void Feed::run() {
  std::string last_problem;
  while (!stopping_.load()) {
    try {
      stream();
    } catch (const std::exception& problem) {
      if (problem.what() != last_problem) std::cerr << "rispa-web: rispad: " << problem.what() << std::endl;
      last_problem = problem.what();
    }
    history_.set_connected(false);
    for (int i = 0; i < 10 && !stopping_.load(); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

void Feed::stream() {
  // Status lines come twice a second: a stream silent for 3 s is treated as gone.
  service::CommandClient client(socket_path_, std::chrono::milliseconds(3000));
  const nlohmann::json subscribed = client.request(
      {{"cmd", "subscribe"},
       {"rate_hz", rate_hz_},
       {"status_hz", 2},
       {"fields",
        {"state", "position_mm", "reference_mm", "command_kpa", "pressure_kpa", "latency_us", "exec_us"}}});
  if (!subscribed.value("ok", false))
    throw std::runtime_error("subscription refused: " + subscribed.value("error", std::string("?")));
  history_.set_connected(true, subscribed.at("hcs").get<std::size_t>());
  std::cerr << "rispa-web: subscribed to " << socket_path_ << " at " << subscribed.at("rate_hz") << " Hz"
            << std::endl;
  while (!stopping_.load()) {
    const nlohmann::json line = nlohmann::json::parse(client.read_reply_line());
    const std::string type = line.value("type", "");
    if (type == "sample") {
      history_.add(sample_from_json(line));
    } else if (type == "status") {
      history_.set_status(line);
    }
  }
}

}  // namespace rispa::web
