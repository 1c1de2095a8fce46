#include "drivers/linux/linux_i2c_bus.hpp"

#include <fcntl.h>
#include <linux/i2c-dev.h>
#include <linux/i2c.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <system_error>
#include <utility>

extern "C" {
#include <i2c/smbus.h>
}

namespace rispa::drivers::linux_backend {

namespace {
constexpr unsigned long kRequiredFunctions = I2C_FUNC_SMBUS_READ_BYTE | I2C_FUNC_SMBUS_WRITE_BYTE |
                                             I2C_FUNC_SMBUS_READ_WORD_DATA | I2C_FUNC_SMBUS_WRITE_WORD_DATA;
}

LinuxI2cBus::LinuxI2cBus(std::string path)
    : path_(std::move(path)), fd_(::open(path_.c_str(), O_RDWR | O_CLOEXEC)) {
  if (fd_ < 0) throw std::system_error(errno, std::generic_category(), "open " + path_);
  unsigned long functions = 0;
  if (::ioctl(fd_, I2C_FUNCS, &functions) < 0) {
    const int error = errno;
    ::close(fd_);
    throw std::system_error(error, std::generic_category(), "I2C_FUNCS on " + path_);
  }
  if ((functions & kRequiredFunctions) != kRequiredFunctions) {
    ::close(fd_);
    throw std::system_error(EOPNOTSUPP, std::generic_category(),
                            path_ + " lacks SMBus byte / word data transfers");
  }
}

LinuxI2cBus::~LinuxI2cBus() {
  if (fd_ >= 0) ::close(fd_);
}

IoStatus LinuxI2cBus::target(std::uint8_t address) noexcept {
  if (current_address_ == address) return IoStatus::ok;
  // I2C_SLAVE (not _FORCE): an address claimed by a kernel driver gives EBUSY instead of a clash.
  if (::ioctl(fd_, I2C_SLAVE, static_cast<unsigned long>(address)) < 0) {
    current_address_ = -1;
    errors_.increment();
    return i2c_status_from_errno(errno);
  }
  current_address_ = address;
  return IoStatus::ok;
}

IoStatus LinuxI2cBus::result(int rc) noexcept {
  transfers_.increment();
  if (rc >= 0) return IoStatus::ok;
  errors_.increment();
  return i2c_status_from_errno(-rc);  // libi2c returns -errno
}

IoStatus LinuxI2cBus::write_byte(std::uint8_t address, std::uint8_t value) noexcept {
  if (const IoStatus s = target(address); s != IoStatus::ok) return s;
  return result(i2c_smbus_write_byte(fd_, value));
}

IoResult<std::uint8_t> LinuxI2cBus::read_byte(std::uint8_t address) noexcept {
  if (const IoStatus s = target(address); s != IoStatus::ok) return {s, 0};
  const int rc = i2c_smbus_read_byte(fd_);
  const IoStatus s = result(rc);
  return {s, s == IoStatus::ok ? static_cast<std::uint8_t>(rc) : std::uint8_t{0}};
}

IoStatus LinuxI2cBus::write_word(std::uint8_t address, std::uint8_t reg, std::uint16_t value) noexcept {
  if (const IoStatus s = target(address); s != IoStatus::ok) return s;
  return result(i2c_smbus_write_word_data(fd_, reg, value));
}

IoResult<std::uint16_t> LinuxI2cBus::read_word(std::uint8_t address, std::uint8_t reg) noexcept {
  if (const IoStatus s = target(address); s != IoStatus::ok) return {s, 0};
  const int rc = i2c_smbus_read_word_data(fd_, reg);
  const IoStatus s = result(rc);
  return {s, s == IoStatus::ok ? static_cast<std::uint16_t>(rc) : std::uint16_t{0}};
}

}  // namespace rispa::drivers::linux_backend
