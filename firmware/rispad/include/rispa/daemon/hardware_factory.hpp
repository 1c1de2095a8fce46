#pragma once
// The backend the configuration asks for: [hardware] backend = "linux" | "sim".

#include <memory>

#include "rispa/daemon/device_hardware.hpp"

namespace rispa::daemon {

// Throws std::system_error / std::invalid_argument naming the device that could not be opened.
std::unique_ptr<DeviceHardware> make_hardware(const Configuration& configuration);

}  // namespace rispa::daemon
