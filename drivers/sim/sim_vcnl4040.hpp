#pragma once
// Register-level VCNL4040: the register file with the datasheet's power-up values, PS_DATA updated
// once per sample period (IT x duty) from the plant while PS_SD is clear, no data before the first
// sample after switch-on.
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>

#include "drivers/hal/status.hpp"
#include "drivers/sim/plant_port.hpp"

namespace rispa::drivers::sim {

struct SensorFaults {
  bool stuck = false;         // PS_DATA frozen at its last value
  bool disconnected = false;  // address NACK; reconnecting powers it up again (register defaults)
  bool wrong_id = false;      // another part at 0x60: power-up registers and ID 0x1058
  bool saturated = false;     // PS_DATA at full scale
};

class SimVcnl4040 {
 public:
  static constexpr std::uint16_t kOtherPartId = 0x1058;

  explicit SimVcnl4040(std::size_t plant_channel) noexcept : plant_channel_(plant_channel) { power_up(); }

  // Device side of the bus (called by SimI2cBus when the device is reachable).
  IoStatus write_word(std::uint8_t reg, std::uint16_t value) noexcept;
  IoResult<std::uint16_t> read_word(std::uint8_t reg) noexcept;
  [[nodiscard]] bool acknowledges() const noexcept { return !faults_.disconnected; }

  void advance_to(std::chrono::nanoseconds now, PlantPort& plant) noexcept;

  void set_faults(const SensorFaults& faults) noexcept;
  [[nodiscard]] const SensorFaults& faults() const noexcept { return faults_; }
  [[nodiscard]] std::uint16_t register_value(std::uint8_t reg) const noexcept { return regs_[reg & 0x0FU]; }
  [[nodiscard]] std::size_t plant_channel() const noexcept { return plant_channel_; }
  [[nodiscard]] bool powered_on() const noexcept;

 private:
  void power_up() noexcept;

  std::size_t plant_channel_;
  std::array<std::uint16_t, 16> regs_{};
  SensorFaults faults_{};
  bool sampling_ = false;
  bool sample_scheduled_ = false;
  std::chrono::nanoseconds now_{0};
  std::chrono::nanoseconds next_sample_{0};
};

}  // namespace rispa::drivers::sim
