#pragma once
// What the control loop sees of the range sensors: one reading per HCS per period.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace rispa::drivers {

enum class SensorStatus : std::uint8_t {
  ok,               // healthy: the reading is valid
  recovering,       // the reading is valid but the sensor has not yet had recovery_periods good periods
  not_initialised,  // init() has not succeeded yet
  nack,             // a transfer was not acknowledged (data NACK, lost arbitration, timeout)
  disconnected,     // the sensor does not acknowledge its address
  mux_error,        // the TCA9548A did not accept or confirm the channel selection
  wrong_id,         // the ID register is not 0x0186
  config_mismatch,  // a configuration register read back differs from what was written (reset?)
  stuck,            // PS_DATA has not changed for stuck_periods periods
  saturated,        // PS_DATA at full scale (65535 or 4095): the target is too close or too reflective
};

[[nodiscard]] std::string_view to_string(SensorStatus status) noexcept;

struct RangeReading {
  std::uint16_t counts = 0;
  double distance_mm = 0.0;  // through the sensor's calibration table; meaningful when ok or recovering
  SensorStatus status = SensorStatus::not_initialised;
  [[nodiscard]] bool healthy() const noexcept { return status == SensorStatus::ok; }
};

class RangeSensorArray {
 public:
  virtual ~RangeSensorArray() = default;
  [[nodiscard]] virtual std::size_t size() const noexcept = 0;
  // Hot path, once per period: reads every sensor into out (out.size() == size()). A sensor that
  // failed re-initialises itself inside this call, so recovery needs no other call.
  virtual void read(std::span<RangeReading> out) noexcept = 0;
  // Non-RT: a human-readable dump of configuration, health and counters.
  [[nodiscard]] virtual std::string status() const = 0;
};

}  // namespace rispa::drivers
