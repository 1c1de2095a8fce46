#include "drivers/sim/sim_gpio_line.hpp"

namespace rispa::drivers::sim {

IoStatus SimGpioLine::set_value(bool active) noexcept {
  if (fail_) return IoStatus::no_device;
  value_ = active;
  ++writes_;
  return IoStatus::ok;
}

IoResult<std::uint32_t> SimGpioLine::drain_edge_events() noexcept {
  if (fail_) return {IoStatus::no_device, 0};
  const std::uint32_t edges = pending_edges_;
  pending_edges_ = 0;
  return {IoStatus::ok, edges};
}

void SimGpioLine::drive(bool active) noexcept {
  if (active != value_) ++pending_edges_;
  value_ = active;
}

}  // namespace rispa::drivers::sim
