#pragma once
// A simulated I2C bus: TCA9548A muxes and VCNL4040 register files behind them or directly on the
// bus, with bus-level fault injection. Implements the I2cBus transport, so the real mux and
// sensor drivers run on it unchanged.
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "drivers/hal/i2c.hpp"
#include "drivers/sim/plant_port.hpp"
#include "drivers/sim/sim_vcnl4040.hpp"

namespace rispa::drivers::sim {

class SimI2cBus final : public I2cBus {
 public:
  static constexpr std::size_t kMuxChannels = 8;

  // Adds a TCA9548A at address (power-up: every channel off). Returns false if the address is taken.
  bool add_mux(std::uint8_t address);
  // Adds a VCNL4040 reading plant channel `plant_channel`, behind mux (address, channel) or directly.
  SimVcnl4040& add_sensor(std::optional<std::pair<std::uint8_t, std::uint8_t>> mux,
                          std::size_t plant_channel);

  IoStatus write_byte(std::uint8_t address, std::uint8_t value) noexcept override;
  IoResult<std::uint8_t> read_byte(std::uint8_t address) noexcept override;
  IoStatus write_word(std::uint8_t address, std::uint8_t reg, std::uint16_t value) noexcept override;
  IoResult<std::uint16_t> read_word(std::uint8_t address, std::uint8_t reg) noexcept override;

  void advance_to(std::chrono::nanoseconds now, PlantPort& plant) noexcept;

  // Faults: after `after_transfers` good transfers, the next `count` transfers get a data NACK;
  // each transfer NACKs with probability `rate` (deterministic generator seeded with `seed`; rate 0
  // turns it off).
  void inject_nack(std::uint32_t count, std::uint32_t after_transfers = 0) noexcept {
    nack_skip_ = after_transfers;
    nack_next_ = count;
  }
  void set_nack_rate(double rate, std::uint64_t seed = 1) noexcept;
  // Fault: the TCA9548A at `address` stops answering (address NACK): channel selects fail.
  void set_mux_failed(std::uint8_t address, bool failed) noexcept;

  [[nodiscard]] std::uint64_t transfers() const noexcept { return transfers_; }
  [[nodiscard]] std::uint64_t mux_writes() const noexcept { return mux_writes_; }
  [[nodiscard]] std::uint8_t mux_control(std::uint8_t address) const noexcept;

 private:
  struct Mux {
    std::uint8_t address = 0;
    std::uint8_t control = 0;
    bool failed = false;
  };
  struct Attached {
    std::unique_ptr<SimVcnl4040> device;
    std::optional<std::pair<std::uint8_t, std::uint8_t>> mux;
  };
  enum class Route : std::uint8_t { none, conflict, found };
  bool fault_nack() noexcept;
  Mux* find_mux(std::uint8_t address) noexcept;
  Route route(std::uint8_t address, SimVcnl4040*& device) noexcept;

  std::vector<Mux> muxes_;
  std::vector<Attached> sensors_;
  std::uint32_t nack_skip_ = 0;
  std::uint32_t nack_next_ = 0;
  double nack_rate_ = 0.0;
  std::uint64_t rng_state_ = 1;
  std::uint64_t transfers_ = 0;
  std::uint64_t mux_writes_ = 0;
};

}  // namespace rispa::drivers::sim
