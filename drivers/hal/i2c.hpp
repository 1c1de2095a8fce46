#pragma once
// I2C transport: one bus (one /dev/i2c-N), SMBus byte and word transfers to a 7-bit address.
// The Linux backend is linux/linux_i2c_bus.hpp, the simulated one sim/sim_i2c_bus.hpp.
#include <cstdint>

#include "drivers/hal/status.hpp"

namespace rispa::drivers {

class I2cBus {
 public:
  virtual ~I2cBus() = default;
  // SMBus "send byte" / "receive byte" (no register): the TCA9548A control register.
  virtual IoStatus write_byte(std::uint8_t address, std::uint8_t value) noexcept = 0;
  virtual IoResult<std::uint8_t> read_byte(std::uint8_t address) noexcept = 0;
  // SMBus "write word data" / "read word data": register byte, then low byte, high byte.
  virtual IoStatus write_word(std::uint8_t address, std::uint8_t reg, std::uint16_t value) noexcept = 0;
  virtual IoResult<std::uint16_t> read_word(std::uint8_t address, std::uint8_t reg) noexcept = 0;
};

// One device on a bus: the bus plus its address.
class I2cDevice {
 public:
  I2cDevice(I2cBus& bus, std::uint8_t address) noexcept : bus_(&bus), address_(address) {}
  IoStatus write_byte(std::uint8_t value) noexcept { return bus_->write_byte(address_, value); }
  IoResult<std::uint8_t> read_byte() noexcept { return bus_->read_byte(address_); }
  IoStatus write_word(std::uint8_t reg, std::uint16_t value) noexcept {
    return bus_->write_word(address_, reg, value);
  }
  IoResult<std::uint16_t> read_word(std::uint8_t reg) noexcept { return bus_->read_word(address_, reg); }
  [[nodiscard]] std::uint8_t address() const noexcept { return address_; }
  [[nodiscard]] I2cBus& bus() const noexcept { return *bus_; }

 private:
  I2cBus* bus_;
  std::uint8_t address_;
};

}  // namespace rispa::drivers
