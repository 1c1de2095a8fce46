#pragma once
// The five range sensors as one RangeSensorArray: builds the sensor drivers and the TCA9548A
// muxes they sit behind from the configuration, over buses the caller provides (Linux /dev/i2c-N
// backends on the board, sim::SimI2cBus in simulation).
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "drivers/hal/i2c.hpp"
#include "drivers/hal/range_sensor_array.hpp"
#include "drivers/tca9548a/tca9548a.hpp"
#include "drivers/vcnl4040/config.hpp"
#include "drivers/vcnl4040/vcnl4040.hpp"

namespace rispa::drivers::vcnl4040 {

class Vcnl4040Array final : public RangeSensorArray {
 public:
  // Returns the bus for a configured bus path; called once per distinct path during construction.
  using BusProvider = std::function<I2cBus&(const std::string& bus_path)>;

  // Throws std::invalid_argument with validate()'s message on an invalid configuration.
  Vcnl4040Array(std::vector<SensorConfig> configs, const BusProvider& buses);

  // Non-RT, before arming: initialises every sensor; the statuses in configuration order.
  std::vector<SensorStatus> init();

  [[nodiscard]] std::size_t size() const noexcept override { return sensors_.size(); }
  void read(std::span<RangeReading> out) noexcept override;
  [[nodiscard]] std::string status() const override;

 private:
  std::map<std::string, std::unique_ptr<tca9548a::MuxBus>> mux_buses_;
  std::vector<std::unique_ptr<tca9548a::Tca9548a>> muxes_;
  std::vector<std::unique_ptr<Vcnl4040>> sensors_;
};

}  // namespace rispa::drivers::vcnl4040
