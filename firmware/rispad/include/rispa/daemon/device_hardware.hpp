#pragma once
// The Hardware both backends share: the real drivers (VCNL4040 array, valve node, board lines)
// over transports that are either Linux devices or the simulated board. Only the transports differ.

#include <chrono>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "drivers/gpio/board_lines.hpp"
#include "drivers/hal/can.hpp"
#include "drivers/hal/gpio.hpp"
#include "drivers/valve_node/valve_node.hpp"
#include "drivers/vcnl4040/vcnl4040_array.hpp"
#include "rispa/daemon/calibration_sampling.hpp"
#include "rispa/daemon/hardware.hpp"
#include "rispa/daemon/sim_faults.hpp"

namespace rispa::daemon {

class Transports {
 public:
  virtual ~Transports() = default;
  virtual drivers::vcnl4040::Vcnl4040Array::BusProvider bus_provider() = 0;
  virtual drivers::CanSocket& can() = 0;
  // The CAN controller's state, counters and queue length; not for the control thread (CanBusWatch).
  virtual drivers::CanBusMonitor& can_monitor() = 0;
  virtual drivers::GpioLine& valve_enable() = 0;
  virtual drivers::GpioLine& estop() = 0;
  virtual drivers::GpioLine* status_led() = 0;  // null when the board has none
  virtual void advance(std::chrono::nanoseconds now, std::chrono::nanoseconds period) noexcept = 0;
  // Start of a period, before the drivers read (the simulated rig applies injected faults here).
  virtual void begin_period() noexcept {}
  // Run-time fault injection: only the simulated rig has it (null on the board).
  virtual SimFaultRequests* sim_fault_requests() noexcept { return nullptr; }
  // The simulated rig's gauge blocks for a sensor calibration (null on the board).
  virtual SimHoldRequests* sim_hold_requests() noexcept { return nullptr; }
  [[nodiscard]] virtual bool has_truth() const noexcept { return false; }
  virtual void truth(std::span<double> position_mm) const noexcept { (void)position_mm; }
};

class DeviceHardware final : public Hardware {
 public:
  DeviceHardware(const Configuration& configuration, std::unique_ptr<Transports> transports);

  std::vector<std::string> initialise(std::chrono::nanoseconds now) override;
  void read(std::chrono::nanoseconds now, Measurement& out) noexcept override;
  bool write(std::span<const double> pressure_kpa, bool valve_enable,
             std::chrono::nanoseconds now) noexcept override;
  void advance(std::chrono::nanoseconds now, std::chrono::nanoseconds period) noexcept override;
  void vent_now(std::chrono::nanoseconds now) noexcept override;
  void stop() noexcept override;
  [[nodiscard]] bool has_truth() const noexcept override { return transports_->has_truth(); }
  void truth(std::span<double> position_mm) const noexcept override { transports_->truth(position_mm); }
  [[nodiscard]] std::string status() const override;

  [[nodiscard]] Transports& transports() noexcept { return *transports_; }
  // Frames the kernel refused with ENOBUFS (any thread).
  [[nodiscard]] uint64_t can_tx_enobufs() const noexcept { return valves_.tx_enobufs(); }

 private:
  std::unique_ptr<Transports> transports_;
  drivers::vcnl4040::Vcnl4040Array sensors_;
  drivers::valve_node::ValveNode valves_;
  drivers::gpio::BoardLines lines_;
  std::vector<drivers::RangeReading> readings_;  // sized at construction
  std::vector<double> vent_kpa_;
  bool status_led_ = false;
};

}  // namespace rispa::daemon
