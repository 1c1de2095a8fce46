#pragma once
// The loop's view of the rig (ros2_control style): read() at the start of a period, write() after
// the controller, advance() to let the period pass. Two siblings implement it over the same
// drivers: the Linux transports on the board, and the mock devices plus the simulated plant.
// read/write/advance/vent_now are the hot path: noexcept and allocation-free.

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "drivers/hal/digital_lines.hpp"
#include "drivers/hal/pressure_output_array.hpp"
#include "drivers/hal/range_sensor_array.hpp"
#include "rispa/daemon/configuration.hpp"

namespace rispa::daemon {

// One period's inputs, fixed size (it is copied into the telemetry record).
struct Measurement {
  std::size_t hcs_count = 0;
  std::array<double, kMaxHcs> position_mm{};   // calibrated sensor reading (radial contraction)
  std::array<uint16_t, kMaxHcs> counts{};      // the sensor's raw reading (what a calibration fits)
  std::array<double, kMaxHcs> pressure_kpa{};  // valve node feedback (regulator outlet)
  std::array<drivers::SensorStatus, kMaxHcs> sensor{};
  std::array<drivers::ChannelStatus, kMaxHcs> channel{};
  drivers::LinkStatus link = drivers::LinkStatus::not_started;
  drivers::EstopState estop{};
  uint64_t can_tx_enobufs = 0;  // CAN frames refused with ENOBUFS since start (a full transmit queue)
};

class Hardware {
 public:
  virtual ~Hardware() = default;

  // Non-RT, before the loop: initialise the sensors (ID, configuration read-back) and start the
  // valve node. Returns one line per problem (empty: the devices answered).
  virtual std::vector<std::string> initialise(std::chrono::nanoseconds now) = 0;

  virtual void read(std::chrono::nanoseconds now, Measurement& out) noexcept = 0;
  // Sends the set-points (kPa) and drives valve_enable. Returns false when the actuation was missed
  // (set-points not queued) or the enable line failed.
  virtual bool write(std::span<const double> pressure_kpa, bool valve_enable,
                     std::chrono::nanoseconds now) noexcept = 0;
  // The period [now, now + period) passes (the simulated plant and mocks step; no-op on the board).
  virtual void advance(std::chrono::nanoseconds now, std::chrono::nanoseconds period) noexcept = 0;
  // Last-resort safe state from any thread (terminate handler, shutdown): vent, drop valve_enable.
  virtual void vent_now(std::chrono::nanoseconds now) noexcept = 0;
  // Sends NMT stop after venting (shutdown).
  virtual void stop() noexcept = 0;

  // The plant's true positions (mm), only with the simulated plant.
  [[nodiscard]] virtual bool has_truth() const noexcept { return false; }
  virtual void truth(std::span<double> position_mm) const noexcept { (void)position_mm; }

  // Non-RT: human-readable driver dumps for status.
  [[nodiscard]] virtual std::string status() const = 0;
};

}  // namespace rispa::daemon
