#pragma once
// The board's digital lines as the control loop sees them.
#include <cstdint>
#include <string>

#include "drivers/hal/status.hpp"

namespace rispa::drivers {

struct EstopState {
  bool pressed = true;            // the line's level after the events: fail safe (pressed) on error
  std::uint32_t edge_events = 0;  // edges since the last poll: a press released within one period still shows
  IoStatus status = IoStatus::ok;
  // Any edge trips: a bounce or a short press while armed must not go unnoticed; edges while the
  // loop is disarmed (releasing the button before arming) are drained by the same poll.
  [[nodiscard]] bool trip() const noexcept { return pressed || edge_events > 0 || status != IoStatus::ok; }
};

class DigitalLines {
 public:
  virtual ~DigitalLines() = default;
  // valve_enable powers the regulators (false = vent, the wired fail-safe default).
  virtual IoStatus set_valve_enable(bool enabled) noexcept = 0;
  // No-op (ok) when the board has no status LED.
  virtual IoStatus set_status_led(bool on) noexcept = 0;
  // Hot path: drains the e-stop's edge events and reads its level.
  virtual EstopState poll_estop() noexcept = 0;
  [[nodiscard]] virtual std::string status() const = 0;
};

}  // namespace rispa::drivers
