#pragma once
// The drivers' plain configuration structs, filled from the validated TOML sections.

#include <string>
#include <vector>

#include "drivers/gpio/config.hpp"
#include "drivers/valve_node/config.hpp"
#include "drivers/vcnl4040/config.hpp"
#include "rispa/daemon/configuration.hpp"

namespace rispa::daemon {

// One [[sensor]] as the driver's configuration, named `name` in the driver's messages.
drivers::vcnl4040::SensorConfig sensor_driver_config(const SensorConfig& sensor, std::string name);
std::vector<drivers::vcnl4040::SensorConfig> sensor_driver_configs(const Configuration& configuration);
drivers::valve_node::ValveNodeConfig valve_node_driver_config(const Configuration& configuration);
drivers::gpio::GpioConfig gpio_driver_config(const Configuration& configuration);

}  // namespace rispa::daemon
