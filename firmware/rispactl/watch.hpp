#pragma once
// `rispactl watch`: subscribes on rispad's socket and prints its lines (one JSON object each) until
// `count` samples were printed (0: until rispad ends the stream or the user interrupts).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace rispa::ctl {

// {"cmd":"subscribe"[,"rate_hz":..][,"fields":[..]]}; rate_hz 0: every period.
nlohmann::json watch_request(double rate_hz, const std::vector<std::string>& fields);

// Exit status as rispactl's: 0 done (count reached), 1 the subscription was refused, 2 the connection
// failed or rispad ended the stream.
int watch(const std::string& socket_path, double rate_hz, const std::vector<std::string>& fields,
          uint64_t count);

}  // namespace rispa::ctl
