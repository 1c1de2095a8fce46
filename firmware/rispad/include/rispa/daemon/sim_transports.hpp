#pragma once
// The simulated rig: the drivers' mock devices (register-level sensors behind a mux, the CAN valve
// node, GPIO lines) wired to model's SimulatedPlant through the PlantPort the mocks ask.

#include <array>
#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "drivers/sim/plant_port.hpp"
#include "drivers/sim/sim_board.hpp"
#include "rispa/daemon/device_hardware.hpp"
#include "rispa/daemon/published_status.hpp"
#include "rispa/daemon/sim_faults.hpp"
#include "rispa/model/simulated_plant.hpp"

namespace rispa::daemon {

// PlantPort over SimulatedPlant: counts from the plant's sensor curve scaled by the sensor's gain
// (the curve is the reference gain 1T / 50 mA / 1 pulse), set-points and outlet pressures in kPa.
// Final, and never deleted through PlantPort (whose destructor is protected): no virtual destructor needed.
// NOLINTNEXTLINE(cppcoreguidelines-virtual-class-destructor)
class PlantAdapter final : public drivers::sim::PlantPort {
 public:
  explicit PlantAdapter(model::SimulatedPlant& plant) noexcept : plant_(&plant) {}
  double proximity_counts(std::size_t channel, double gain_vs_reference) override;
  void set_pressure_setpoint_kpa(std::size_t channel, double pressure_kpa) override;
  double outlet_pressure_kpa(std::size_t channel) override;

 private:
  model::SimulatedPlant* plant_;
  std::array<double, kMaxHcs> setpoints_pa_{};
};

class SimTransports final : public Transports {
 public:
  explicit SimTransports(const Configuration& configuration);

  drivers::vcnl4040::Vcnl4040Array::BusProvider bus_provider() override { return board_.bus_provider(); }
  drivers::CanSocket& can() override { return board_.can(); }
  drivers::CanBusMonitor& can_monitor() override { return board_.can(); }
  drivers::GpioLine& valve_enable() override { return board_.valve_enable(); }
  drivers::GpioLine& estop() override { return board_.estop(); }
  drivers::GpioLine* status_led() override { return &board_.status_led(); }
  void advance(std::chrono::nanoseconds now, std::chrono::nanoseconds period) noexcept override;
  void begin_period() noexcept override;
  SimFaultRequests* sim_fault_requests() noexcept override { return &fault_requests_; }
  SimHoldRequests* sim_hold_requests() noexcept override { return &hold_requests_; }
  [[nodiscard]] bool has_truth() const noexcept override { return true; }
  void truth(std::span<double> position_mm) const noexcept override;

  // Fault injection and inspection (tests, between periods, on the control thread).
  [[nodiscard]] drivers::sim::SimBoard& board() noexcept { return board_; }
  [[nodiscard]] model::SimulatedPlant& plant() noexcept { return *plant_; }
  void inject(SimFault fault, std::size_t hcs_index) noexcept;
  // The loop's published status, whose program clock times a scheduled fault (set before the loop
  // starts; without it a scheduled fault waits for ever).
  void follow_program(const PublishedStatus* status) noexcept { program_status_ = status; }

  // What the rig's devices hold after each period, readable from any thread (status "rig"): the
  // valve node's last set-points (raw 16-bit), the pressures its outputs drive (kPa: 0 once vented,
  // unpowered or timed out) and the valve_enable line. The mock devices' own state, not what the
  // loop meant to write.
  [[nodiscard]] std::vector<uint16_t> rig_setpoints_raw() const;
  [[nodiscard]] std::vector<double> rig_outputs_kpa() const;
  [[nodiscard]] bool rig_valve_enable() const noexcept { return rig_enable_.load(std::memory_order_relaxed); }

 private:
  struct SensorRoute {
    drivers::sim::SimI2cBus* bus = nullptr;
    std::optional<uint8_t> mux_address;
  };
  void publish_rig() noexcept;

  std::unique_ptr<model::SimulatedPlant> plant_;
  PlantAdapter adapter_;
  drivers::sim::SimBoard board_;
  std::vector<SensorRoute> routes_;  // per HCS, resolved at construction
  SimFaultRequests fault_requests_;
  SimHoldRequests hold_requests_;
  const PublishedStatus* program_status_ = nullptr;
  bool error_passive_ = false;  // control thread: what `clear` has to undo
  bool emcy_raised_ = false;
  bool estop_pressed_ = false;
  std::array<std::atomic<uint16_t>, kMaxHcs> rig_setpoints_{};
  std::array<std::atomic<double>, kMaxHcs> rig_outputs_kpa_{};
  std::atomic<bool> rig_enable_{false};
};

}  // namespace rispa::daemon
