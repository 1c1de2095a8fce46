#include "drivers/valve_node/config.hpp"

#include <cmath>

#include "drivers/valve_node/protocol.hpp"

namespace rispa::drivers::valve_node {

std::optional<std::string> ValveNodeConfig::validate() const {
  if (interface.empty()) return std::string("valve node: empty CAN interface name");
  if (node_id < 1 || node_id > 127)
    return "valve node: node id " + std::to_string(node_id) + " outside 1..127";
  if (channel_count < 1 || channel_count > kMaxChannels) {
    return "valve node: channel count " + std::to_string(channel_count) + " outside 1..8";
  }
  if (!(full_scale_kpa > 0.0) || !std::isfinite(full_scale_kpa))
    return std::string("valve node: full scale must be > 0 kPa");
  if (heartbeat_timeout_ms == 0) return std::string("valve node: heartbeat timeout must be > 0 ms");
  if (feedback_timeout_ms == 0) return std::string("valve node: feedback timeout must be > 0 ms");
  if (!(stuck_open_margin_kpa > 0.0)) return std::string("valve node: stuck-open margin must be > 0 kPa");
  if (stuck_open_window_periods == 0) return std::string("valve node: stuck-open window must be >= 1 period");
  return std::nullopt;
}

}  // namespace rispa::drivers::valve_node
