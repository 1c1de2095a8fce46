#pragma once
// What the commissioning sessions (calibrate_sensors.cpp, identify_rig.cpp) do with rispad's replies: a
// refusal ends the session, with rispad's reason.

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace rispa::commissioning {

class Refused : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The reply, when it says ok; otherwise throws Refused with rispad's error.
inline nlohmann::json checked(const nlohmann::json& reply) {
  if (!reply.value("ok", false)) throw Refused("rispad: " + reply.value("error", std::string("refused")));
  return reply;
}

}  // namespace rispa::commissioning
