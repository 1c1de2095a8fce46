#pragma once
// What the control loop sees of the valves: all set-points in one call, measured-pressure feedback,
// the link status. Time is passed in explicitly (CLOCK_MONOTONIC on the board, virtual time in sims).
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace rispa::drivers {

enum class LinkStatus : std::uint8_t {
  ok,
  recovering,        // the fault cleared; waiting for recovery_periods good periods
  not_started,       // start() has not been called or failed
  heartbeat_lost,    // no heartbeat from the node within heartbeat_timeout_ms
  not_operational,   // the node's heartbeat reports pre-operational or stopped
  emergency,         // the node sent an EMCY with a non-zero error code
  bus_off,           // the CAN controller went bus-off
  error_passive,     // the CAN controller is error-passive (many bus errors)
  missed_actuation,  // the last set-points could not be queued (ENOBUFS / EAGAIN)
  io_error,          // any other socket error
};

enum class ChannelStatus : std::uint8_t {
  ok,
  no_feedback,  // no TPDO carrying this channel within feedback_timeout_ms
  stuck_open,   // measured pressure above every set-point of the last window by more than the margin
};

[[nodiscard]] std::string_view to_string(LinkStatus status) noexcept;
[[nodiscard]] std::string_view to_string(ChannelStatus status) noexcept;

struct PressureFeedback {
  double pressure_kpa = 0.0;
  ChannelStatus status = ChannelStatus::no_feedback;
};

enum class WriteStatus : std::uint8_t {
  ok,
  missed,  // at least one RPDO could not be queued: counted as a missed actuation
  error,   // the socket failed otherwise (interface down, bus-off)
};

class PressureOutputArray {
 public:
  virtual ~PressureOutputArray() = default;
  [[nodiscard]] virtual std::size_t channel_count() const noexcept = 0;
  // Hot path, at the start of a period: drains received frames (feedback, heartbeat, EMCY, error
  // frames) and updates health. Returns the link status.
  virtual LinkStatus poll(std::chrono::nanoseconds now) noexcept = 0;
  // Hot path: sends every channel's set-point (kPa, clamped to 0..full scale), size() == channel_count().
  virtual WriteStatus write_setpoints(std::span<const double> pressure_kpa,
                                      std::chrono::nanoseconds now) noexcept = 0;
  [[nodiscard]] virtual PressureFeedback feedback(std::size_t channel) const noexcept = 0;
  [[nodiscard]] virtual LinkStatus link_status() const noexcept = 0;
  // Non-RT: a human-readable dump of configuration, health and counters.
  [[nodiscard]] virtual std::string status() const = 0;
};

}  // namespace rispa::drivers
