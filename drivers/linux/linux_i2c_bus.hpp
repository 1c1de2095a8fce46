#pragma once
// I2C through /dev/i2c-N with SMBus transfers (libi2c). One fd per bus; I2C_SLAVE is issued only
// when the target address changes.
#include <cstdint>
#include <string>

#include "drivers/hal/counter.hpp"
#include "drivers/hal/i2c.hpp"

namespace rispa::drivers::linux_backend {

class LinuxI2cBus final : public I2cBus {
 public:
  // Opens the device and checks that the adapter supports SMBus byte and word data transfers.
  // Throws std::system_error naming the path on failure (non-RT, at start-up).
  explicit LinuxI2cBus(std::string path);
  ~LinuxI2cBus() override;
  LinuxI2cBus(const LinuxI2cBus&) = delete;
  LinuxI2cBus& operator=(const LinuxI2cBus&) = delete;
  LinuxI2cBus(LinuxI2cBus&&) = delete;
  LinuxI2cBus& operator=(LinuxI2cBus&&) = delete;

  IoStatus write_byte(std::uint8_t address, std::uint8_t value) noexcept override;
  IoResult<std::uint8_t> read_byte(std::uint8_t address) noexcept override;
  IoStatus write_word(std::uint8_t address, std::uint8_t reg, std::uint16_t value) noexcept override;
  IoResult<std::uint16_t> read_word(std::uint8_t address, std::uint8_t reg) noexcept override;

  [[nodiscard]] const std::string& path() const noexcept { return path_; }
  [[nodiscard]] std::uint64_t transfers() const noexcept { return transfers_.get(); }
  [[nodiscard]] std::uint64_t errors() const noexcept { return errors_.get(); }

 private:
  IoStatus target(std::uint8_t address) noexcept;
  IoStatus result(int rc) noexcept;

  std::string path_;
  int fd_ = -1;
  int current_address_ = -1;
  Counter transfers_;
  Counter errors_;
};

}  // namespace rispa::drivers::linux_backend
