#include "rispa/daemon/linux_transports.hpp"

#include "drivers/valve_node/protocol.hpp"

namespace rispa::daemon {

LinuxTransports::LinuxTransports(const Configuration& configuration) {
  const auto& node = configuration.daemon.valve_node;
  const auto filters = drivers::valve_node::receive_filters(node.node_id);
  can_ = std::make_unique<drivers::linux_backend::LinuxCanSocket>(node.interface, filters,
                                                                  drivers::valve_node::kErrorMask);
  can_monitor_ = std::make_unique<drivers::linux_backend::LinuxCanMonitor>(node.interface);
  const auto& gpio = configuration.daemon.gpio;
  chip_ = std::make_unique<drivers::linux_backend::LinuxGpioChip>(gpio.chip);
  // valve_enable is requested inactive: the regulators stay unpowered (vented) until armed.
  valve_enable_ =
      drivers::linux_backend::LinuxGpioLine::output(*chip_, gpio.valve_enable, gpio.consumer, false);
  estop_ = drivers::linux_backend::LinuxGpioLine::edge_input(*chip_, gpio.estop, gpio.consumer,
                                                             gpio.estop_pull_up);
  if (gpio.status_led)
    status_led_ =
        drivers::linux_backend::LinuxGpioLine::output(*chip_, *gpio.status_led, gpio.consumer, false);
}

drivers::vcnl4040::Vcnl4040Array::BusProvider LinuxTransports::bus_provider() {
  return [this](const std::string& path) -> drivers::I2cBus& {
    auto& bus = buses_[path];
    if (!bus) bus = std::make_unique<drivers::linux_backend::LinuxI2cBus>(path);
    return *bus;
  };
}

}  // namespace rispa::daemon
