// The bus-time figures of drivers/README.md, computed and checked.
#include <catch2/catch.hpp>

#include "drivers/budget/bus_budget.hpp"

using namespace rispa::drivers::budget;

TEST_CASE("I2C transfers in bits on the wire") {
  CHECK(kI2cByteTransferBits == 20);  // S + (addr+W, A) + (data, A) + P
  CHECK(kI2cReadWordBits == 48);      // S + addr+W,A + reg,A + Sr + addr+R,A + low,A + high,N + P
  CHECK(kI2cWriteWordBits == 38);
}

TEST_CASE("I2C time per period for five muxed sensors at 100 and 400 kHz") {
  const unsigned bits = i2c_bits_per_period({});
  CHECK(bits == 5 * (2 * 20 + 2 * 48));  // 680
  CHECK(i2c_time_us(bits, 100e3) == Approx(6800.0));
  CHECK(i2c_time_us(bits, 400e3) == Approx(1700.0));
  I2cPeriodTraffic direct;
  direct.muxed = false;
  CHECK(i2c_bits_per_period(direct) == 480);
}

TEST_CASE("CAN worst-case frame length with bit stuffing") {
  CHECK(can_frame_bits_worst_case(8) == 135);  // 98 stuffed bits + 24 stuff bits + 13
  CHECK(can_frame_bits_worst_case(1) == 65);   // 42 + 10 + 13
  CHECK(can_frame_bits_worst_case(0) == 55);   // 34 + 8 + 13
}

TEST_CASE("CAN bus load at 500 kbit/s: RPDO1+RPDO2 and TPDO1+TPDO2 every 20 ms - heartbeat every 100 ms") {
  const CanPeriodTraffic traffic;
  CHECK(can_bits_per_second(traffic) == Approx(4 * 135 * 50 + 65 * 10));  // 27 650 bit/s
  CHECK(can_bus_load(traffic, 500e3) == Approx(0.0553));
}
