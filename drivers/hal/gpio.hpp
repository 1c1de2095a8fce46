#pragma once
// GPIO transport: one requested line. Values are logical (active = true); the backend applies the
// line's active-low flag.
#include <cstdint>

#include "drivers/hal/status.hpp"

namespace rispa::drivers {

class GpioLine {
 public:
  virtual ~GpioLine() = default;
  virtual IoStatus set_value(bool active) noexcept = 0;
  virtual IoResult<bool> get_value() noexcept = 0;
  // Input lines requested for edge events: drains the pending events without blocking and returns
  // how many there were.
  virtual IoResult<std::uint32_t> drain_edge_events() noexcept = 0;
};

}  // namespace rispa::drivers
