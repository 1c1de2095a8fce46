#pragma once
// The board: /dev/i2c-N buses, the valve node's SocketCAN interface and the libgpiod lines.
// Construction opens every device and throws std::system_error naming the one that failed.

#include <map>
#include <memory>
#include <string>

#include "drivers/linux/linux_can_monitor.hpp"
#include "drivers/linux/linux_can_socket.hpp"
#include "drivers/linux/linux_gpio_line.hpp"
#include "drivers/linux/linux_i2c_bus.hpp"
#include "rispa/daemon/device_hardware.hpp"

namespace rispa::daemon {

class LinuxTransports final : public Transports {
 public:
  explicit LinuxTransports(const Configuration& configuration);

  drivers::vcnl4040::Vcnl4040Array::BusProvider bus_provider() override;
  drivers::CanSocket& can() override { return *can_; }
  drivers::CanBusMonitor& can_monitor() override { return *can_monitor_; }
  drivers::GpioLine& valve_enable() override { return *valve_enable_; }
  drivers::GpioLine& estop() override { return *estop_; }
  drivers::GpioLine* status_led() override { return status_led_.get(); }
  void advance(std::chrono::nanoseconds now, std::chrono::nanoseconds period) noexcept override {
    (void)now;  // real time passes by itself
    (void)period;
  }

 private:
  std::map<std::string, std::unique_ptr<drivers::linux_backend::LinuxI2cBus>> buses_;
  std::unique_ptr<drivers::linux_backend::LinuxCanSocket> can_;
  std::unique_ptr<drivers::linux_backend::LinuxCanMonitor> can_monitor_;
  std::unique_ptr<drivers::linux_backend::LinuxGpioChip> chip_;
  std::unique_ptr<drivers::linux_backend::LinuxGpioLine> valve_enable_;
  std::unique_ptr<drivers::linux_backend::LinuxGpioLine> estop_;
  std::unique_ptr<drivers::linux_backend::LinuxGpioLine> status_led_;
};

}  // namespace rispa::daemon
