#include "drivers/budget/bus_budget.hpp"

namespace rispa::drivers::budget {

unsigned i2c_bits_per_period(const I2cPeriodTraffic& t) noexcept {
  // A mux select is a send-byte write plus its receive-byte read-back (tca9548a.cpp).
  const unsigned per_sensor =
      (t.muxed ? 2 * kI2cByteTransferBits : 0U) + t.word_reads_per_sensor * kI2cReadWordBits;
  return static_cast<unsigned>(t.sensors) * per_sensor;
}

double i2c_time_us(unsigned bits, double clock_hz) noexcept { return bits / clock_hz * 1e6; }

unsigned can_frame_bits_worst_case(unsigned data_bytes) noexcept {
  const unsigned stuffed = 1 + 11 + 1 + 1 + 1 + 4 + 8 * data_bytes + 15;
  // After the first bit, every 4 further bits can force a stuff bit (stuff bits count themselves
  // towards the next run of 5): floor((n - 1) / 4).
  const unsigned stuff_bits = (stuffed - 1) / 4;
  const unsigned fixed = 1 + 2 + 7 + 3;  // CRC delimiter, ACK slot + delimiter, EOF, intermission
  return stuffed + stuff_bits + fixed;
}

double can_bits_per_second(const CanPeriodTraffic& t) noexcept {
  const double pdo_bits =
      (t.rpdos_per_period + t.tpdos_per_period) * static_cast<double>(can_frame_bits_worst_case(8));
  return pdo_bits / t.period_s + can_frame_bits_worst_case(1) / t.heartbeat_period_s;
}

double can_bus_load(const CanPeriodTraffic& t, double bitrate) noexcept {
  return can_bits_per_second(t) / bitrate;
}

}  // namespace rispa::drivers::budget
