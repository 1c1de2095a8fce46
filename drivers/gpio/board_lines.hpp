#pragma once
// The board's lines (valve_enable, estop, optional status LED) over GpioLine transports.
#include <string>

#include "drivers/hal/counter.hpp"
#include "drivers/hal/digital_lines.hpp"
#include "drivers/hal/gpio.hpp"

namespace rispa::drivers::gpio {

class BoardLines final : public DigitalLines {
 public:
  // The lines must outlive this object; status_led may be null.
  BoardLines(GpioLine& valve_enable, GpioLine& estop, GpioLine* status_led) noexcept
      : valve_enable_(&valve_enable), estop_(&estop), status_led_(status_led) {}

  IoStatus set_valve_enable(bool enabled) noexcept override;
  IoStatus set_status_led(bool on) noexcept override;
  EstopState poll_estop() noexcept override;
  [[nodiscard]] std::string status() const override;

 private:
  GpioLine* valve_enable_;
  GpioLine* estop_;
  GpioLine* status_led_;
  Published<bool> valve_enabled_;
  Published<bool> estop_pressed_;
  Counter estop_edges_;
  Counter errors_;
};

}  // namespace rispa::drivers::gpio
