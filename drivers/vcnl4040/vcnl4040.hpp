#pragma once
// VCNL4040 proximity sensor driver (Zephyr style: an immutable configuration, mutable state apart).
//   init():    probe the ID (0x0186), write every configuration register whole from init_table()
//              (the sensor switched on) and read each back.
//   collect(): once per period, read PS_CONF1/2 back (a reset or a different part shows here),
//              then PS_DATA; counts -> mm through the calibration table.
// Both are allocation-free and noexcept: a failed sensor re-initialises itself inside collect().
// A period in which the sensor was (re)initialised reports not_initialised (no sample yet), and so
// does every later period until PS_DATA leaves its power-up 0 (the first sample); a
// read-back mismatch re-initialises at once, so a replaced part reports wrong_id in that period.
#include <array>
#include <cstdint>
#include <string>

#include "drivers/hal/counter.hpp"
#include "drivers/hal/health.hpp"
#include "drivers/hal/i2c.hpp"
#include "drivers/hal/range_sensor_array.hpp"
#include "drivers/tca9548a/tca9548a.hpp"
#include "drivers/vcnl4040/config.hpp"

namespace rispa::drivers::vcnl4040 {

class Vcnl4040 {
 public:
  // mux is null for a sensor wired directly to the bus (config.mux empty). Throws
  // std::invalid_argument with validate()'s message, or when mux and config.mux disagree.
  Vcnl4040(SensorConfig config, I2cBus& bus, tca9548a::Tca9548a* mux);

  SensorStatus init() noexcept;
  RangeReading collect() noexcept;

  [[nodiscard]] const SensorConfig& config() const noexcept { return config_; }
  [[nodiscard]] SensorStatus last_status() const noexcept { return published_status_.get(); }
  [[nodiscard]] std::string status() const;

 private:
  SensorStatus configure() noexcept;
  SensorStatus select_channel() noexcept;
  void record(SensorStatus status) noexcept;
  RangeReading fail(SensorStatus status, std::uint16_t counts) noexcept;
  [[nodiscard]] static SensorStatus from_io(IoStatus status) noexcept;

  // Immutable after construction.
  const SensorConfig config_;
  const Calibration calibration_;
  const std::array<RegisterWrite, kInitWriteCount> init_table_;
  const std::uint16_t full_scale_;

  // Mutable state.
  I2cDevice device_;
  tca9548a::Tca9548a* mux_;
  bool initialised_ = false;
  // Set by a successful configure(): PS_DATA holds its power-up 0 until the first sample (one
  // sample period after switch-on: 5 ms at 1T and duty 1/40, 320 ms at 8T and 1/320), so a 0 read
  // until then is "no sample yet", not a reading (and not a good period for the health filter).
  bool awaiting_sample_ = false;
  HealthFilter health_;
  std::uint16_t last_counts_ = 0;
  std::uint32_t unchanged_periods_ = 0;

  // Counters for the status dump.
  Counter periods_;
  Counter inits_;
  Counter nacks_;
  Counter disconnects_;
  Counter mux_errors_;
  Counter wrong_ids_;
  Counter config_mismatches_;
  Counter stuck_events_;
  Counter saturations_;
  Published<SensorStatus> published_status_;
  Published<std::uint16_t> published_counts_;
};

}  // namespace rispa::drivers::vcnl4040
