#include "watch.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>

#include "rispa/service/command_client.hpp"

namespace rispa::ctl {

nlohmann::json watch_request(double rate_hz, const std::vector<std::string>& fields) {
  nlohmann::json request = {{"cmd", "subscribe"}};
  if (rate_hz > 0.0) request["rate_hz"] = rate_hz;
  if (fields.empty()) return request;
  request["fields"] = fields;
  return request;
}

int watch(const std::string& socket_path, double rate_hz, const std::vector<std::string>& fields,
          uint64_t count) {
  // Status lines come twice a second: a stream silent for longer than this has stalled.
  const auto timeout = std::chrono::milliseconds(5000);
  rispa::service::CommandClient client(socket_path, timeout);
  const nlohmann::json subscribed = client.request(watch_request(rate_hz, fields));
  std::cout << subscribed.dump() << std::endl;
  if (!subscribed.value("ok", false)) return 1;
  uint64_t samples = 0;
  while (count == 0 || samples < count) {
    std::string line;
    try {
      line = client.read_reply_line();
    } catch (const std::exception& error) {
      std::fprintf(stderr, "rispactl watch: %s\n", error.what());
      return 2;
    }
    std::cout << line << std::endl;
    if (line.find(R"("type":"sample")") != std::string::npos) ++samples;
  }
  return 0;
}

}  // namespace rispa::ctl
