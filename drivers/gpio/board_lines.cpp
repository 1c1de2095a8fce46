#include "drivers/gpio/board_lines.hpp"

namespace rispa::drivers::gpio {

IoStatus BoardLines::set_valve_enable(bool enabled) noexcept {
  const IoStatus status = valve_enable_->set_value(enabled);
  if (status == IoStatus::ok) {
    valve_enabled_.set(enabled);
  } else {
    errors_.increment();
  }
  return status;
}

IoStatus BoardLines::set_status_led(bool on) noexcept {
  if (status_led_ == nullptr) return IoStatus::ok;
  const IoStatus status = status_led_->set_value(on);
  if (status != IoStatus::ok) errors_.increment();
  return status;
}

EstopState BoardLines::poll_estop() noexcept {
  EstopState state;
  const IoResult<std::uint32_t> edges = estop_->drain_edge_events();
  const IoResult<bool> level = estop_->get_value();
  if (!edges.ok() || !level.ok()) {
    errors_.increment();
    state.status = edges.ok() ? level.status : edges.status;
    state.pressed = true;  // fail safe: an unreadable e-stop is a pressed one
  } else {
    state.pressed = level.value;
    state.edge_events = edges.value;
  }
  estop_edges_.add(state.edge_events);
  estop_pressed_.set(state.pressed);
  return state;
}

std::string BoardLines::status() const {
  return std::string("gpio: valve_enable ") + (valve_enabled_.get() ? "on" : "off") + ", estop " +
         (estop_pressed_.get() ? "pressed" : "released") + ", estop edges " +
         std::to_string(estop_edges_.get()) + ", errors " + std::to_string(errors_.get()) +
         (status_led_ == nullptr ? ", no status LED" : "");
}

}  // namespace rispa::drivers::gpio
