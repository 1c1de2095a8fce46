#include "drivers/gpio/config.hpp"

namespace rispa::drivers::gpio {

std::optional<std::string> GpioConfig::validate() const {
  if (chip.empty()) return std::string("gpio: empty chip name");
  if (consumer.empty()) return std::string("gpio: empty consumer name");
  if (valve_enable.offset == estop.offset) {
    return "gpio: valve_enable and estop share line " + std::to_string(estop.offset);
  }
  if (status_led && (status_led->offset == valve_enable.offset || status_led->offset == estop.offset)) {
    return "gpio: status LED line " + std::to_string(status_led->offset) + " is already used";
  }
  return std::nullopt;
}

}  // namespace rispa::drivers::gpio
