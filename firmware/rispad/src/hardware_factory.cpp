#include "rispa/daemon/hardware_factory.hpp"

#include "rispa/daemon/linux_transports.hpp"
#include "rispa/daemon/sim_transports.hpp"

namespace rispa::daemon {

std::unique_ptr<DeviceHardware> make_hardware(const Configuration& configuration) {
  std::unique_ptr<Transports> transports;
  if (configuration.daemon.backend == Backend::simulation) {
    transports = std::make_unique<SimTransports>(configuration);
  } else {
    transports = std::make_unique<LinuxTransports>(configuration);
  }
  return std::make_unique<DeviceHardware>(configuration, std::move(transports));
}

}  // namespace rispa::daemon
