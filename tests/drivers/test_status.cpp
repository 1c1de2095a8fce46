// errno -> IoStatus mapping and the health hysteresis.
#include <catch2/catch.hpp>
#include <cerrno>

#include "drivers/hal/health.hpp"
#include "drivers/hal/pressure_output_array.hpp"
#include "drivers/hal/range_sensor_array.hpp"
#include "drivers/hal/status.hpp"

using namespace rispa::drivers;

TEST_CASE("I2C errno values map to the fault they mean (kernel fault-codes.rst)") {
  CHECK(i2c_status_from_errno(0) == IoStatus::ok);
  CHECK(i2c_status_from_errno(ENXIO) == IoStatus::address_nack);
  CHECK(i2c_status_from_errno(EREMOTEIO) == IoStatus::data_nack);
  CHECK(i2c_status_from_errno(EIO) == IoStatus::data_nack);
  CHECK(i2c_status_from_errno(EAGAIN) == IoStatus::arbitration_lost);
  CHECK(i2c_status_from_errno(ETIMEDOUT) == IoStatus::timeout);
  CHECK(i2c_status_from_errno(ENODEV) == IoStatus::no_device);
  CHECK(i2c_status_from_errno(EOPNOTSUPP) == IoStatus::unsupported);
  CHECK(i2c_status_from_errno(EBADF) == IoStatus::invalid);
  CHECK(i2c_status_from_errno(EPERM) == IoStatus::other);
}

TEST_CASE("socket errno values: EAGAIN would block - ENOBUFS is a full queue - ENETDOWN the interface") {
  CHECK(socket_status_from_errno(EAGAIN) == IoStatus::would_block);
  CHECK(socket_status_from_errno(EWOULDBLOCK) == IoStatus::would_block);
  CHECK(socket_status_from_errno(ENOBUFS) == IoStatus::no_buffer);
  CHECK(socket_status_from_errno(ENETDOWN) == IoStatus::network_down);
  CHECK(socket_status_from_errno(ENXIO) == IoStatus::network_down);
  CHECK(socket_status_from_errno(ENODEV) == IoStatus::no_device);
}

TEST_CASE("every status has a name") {
  for (int i = 0; i <= static_cast<int>(IoStatus::other); ++i)
    CHECK(to_string(static_cast<IoStatus>(i)) != "unknown");
  for (int i = 0; i <= static_cast<int>(SensorStatus::saturated); ++i) {
    CHECK(to_string(static_cast<SensorStatus>(i)) != "unknown");
  }
  for (int i = 0; i <= static_cast<int>(LinkStatus::io_error); ++i)
    CHECK(to_string(static_cast<LinkStatus>(i)) != "unknown");
  CHECK(to_string(ChannelStatus::stuck_open) == "stuck_open");
}

TEST_CASE("health: faulty at once - healthy only after N consecutive good periods") {
  HealthFilter h(3);
  CHECK_FALSE(h.healthy());
  CHECK_FALSE(h.update(true));
  CHECK_FALSE(h.update(true));
  CHECK(h.update(true));
  CHECK_FALSE(h.update(false));
  CHECK_FALSE(h.update(true));
  CHECK_FALSE(h.update(false));  // a bad period restarts the count
  CHECK_FALSE(h.update(true));
  CHECK_FALSE(h.update(true));
  CHECK(h.update(true));
  HealthFilter immediate(1);
  CHECK(immediate.update(true));
}
