#pragma once
// What the mock devices need from the simulated plant. drivers/ does not depend on model/: the
// firmware implements this with model's SimulatedPlant.
//   proximity_counts:  the sensor model's counts for HCS `channel` at the current plant state,
//                      multiplied by gain_vs_reference (the sensor's configured IT x LED current x
//                      pulses relative to 1T / 50 mA / 1 pulse; see vcnl4040::gain_vs_reference).
//                      Add noise after the gain. The mock rounds, subtracts PS_CANC and clamps to
//                      12 or 16 bits.
//   set_pressure_setpoint_kpa: the regulator's set-point as the node's DAC drives it (quantised to
//                      the 16-bit PDO encoding, 0 when vented or unpowered); the plant owns the
//                      regulator lag.
//   outlet_pressure_kpa: the regulator's measured outlet pressure, reported in the TPDOs.
// Channels are 0-based (HCS i+1). Called only from SimBoard::advance_to(), in the firmware's
// thread.
#include <cstddef>

namespace rispa::drivers::sim {

class PlantPort {
 public:
  virtual double proximity_counts(std::size_t channel, double gain_vs_reference) = 0;
  virtual void set_pressure_setpoint_kpa(std::size_t channel, double pressure_kpa) = 0;
  virtual double outlet_pressure_kpa(std::size_t channel) = 0;

 protected:
  PlantPort() = default;
  PlantPort(const PlantPort&) = default;
  PlantPort& operator=(const PlantPort&) = default;
  PlantPort(PlantPort&&) = default;
  PlantPort& operator=(PlantPort&&) = default;
  ~PlantPort() = default;
};

}  // namespace rispa::drivers::sim
