#pragma once
// Valve node configuration (plain struct; the firmware fills it from the TOML file).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace rispa::drivers::valve_node {

struct ValveNodeConfig {
  std::string interface = "can0";
  std::uint8_t node_id = 0x10;               // 1..127
  std::size_t channel_count = 5;             // 1..8: RPDO1 carries 1-4, RPDO2 5-8
  double full_scale_kpa = 100.0;             // 65535 <-> full scale
  std::uint32_t heartbeat_timeout_ms = 250;  // the node beats every 100 ms: one lost beat is not a fault
  std::uint32_t feedback_timeout_ms = 100;   // TPDO age after which a channel has no feedback
  std::uint32_t recovery_periods = 5;        // good periods before a recovered link is ok again
  std::uint32_t node_rpdo_timeout_ms = 100;  // the node vents after this long without an RPDO (counted)
  // A channel whose measured pressure exceeds the largest set-point of the last window by more
  // than the margin is stuck open. The window must outlast the regulator's lag (~50 ms).
  double stuck_open_margin_kpa = 10.0;
  std::uint32_t stuck_open_window_periods = 25;

  // Empty when valid, otherwise the reason.
  [[nodiscard]] std::optional<std::string> validate() const;
};

}  // namespace rispa::drivers::valve_node
