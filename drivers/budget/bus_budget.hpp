#pragma once
// Bus time per control period, counted in bits on the wire (drivers/README.md "Bus budget").
#include <cstddef>

namespace rispa::drivers::budget {

// I2C (7-bit addressing): start and stop are one bit time each, every byte is 8 bits plus its ACK.
inline constexpr unsigned kI2cStartBits = 1;
inline constexpr unsigned kI2cStopBits = 1;
inline constexpr unsigned kI2cByteBits = 9;
// SMBus send byte / receive byte: S, address+R/W, data, P.
inline constexpr unsigned kI2cByteTransferBits = kI2cStartBits + 2 * kI2cByteBits + kI2cStopBits;
// SMBus read word: S, address+W, register, Sr, address+R, low, high (master NACK), P.
inline constexpr unsigned kI2cReadWordBits =
    kI2cStartBits + 2 * kI2cByteBits + kI2cStartBits + 3 * kI2cByteBits + kI2cStopBits;
// SMBus write word: S, address+W, register, low, high, P.
inline constexpr unsigned kI2cWriteWordBits = kI2cStartBits + 4 * kI2cByteBits + kI2cStopBits;

struct I2cPeriodTraffic {
  std::size_t sensors = 5;
  bool muxed = true;                   // one mux select (write + read-back) per sensor
  unsigned word_reads_per_sensor = 2;  // PS_CONF1/2 read-back and PS_DATA
};
[[nodiscard]] unsigned i2c_bits_per_period(const I2cPeriodTraffic& traffic) noexcept;
[[nodiscard]] double i2c_time_us(unsigned bits, double clock_hz) noexcept;

// CAN 2.0A data frame: SOF, 11-bit id, RTR, IDE, r0, 4-bit DLC, data, 15-bit CRC are stuffed (worst
// case one stuff bit per 4 bits after the first); CRC delimiter, ACK slot + delimiter, 7-bit EOF
// and 3-bit intermission are not.
[[nodiscard]] unsigned can_frame_bits_worst_case(unsigned data_bytes) noexcept;

struct CanPeriodTraffic {
  double period_s = 0.020;
  unsigned rpdos_per_period = 2;      // RPDO1 + RPDO2, 8 bytes each
  unsigned tpdos_per_period = 2;      // TPDO1 + TPDO2, 8 bytes each, at the loop rate
  double heartbeat_period_s = 0.100;  // 1 byte
};
[[nodiscard]] double can_bits_per_second(const CanPeriodTraffic& traffic) noexcept;
[[nodiscard]] double can_bus_load(const CanPeriodTraffic& traffic, double bitrate) noexcept;

}  // namespace rispa::drivers::budget
