#include "drivers/sim/sim_board.hpp"

#include <stdexcept>

namespace rispa::drivers::sim {

SimBoard::SimBoard(std::span<const vcnl4040::SensorConfig> sensors, const ValveNodeSimConfig& node,
                   PlantPort& plant)
    : plant_(&plant), node_(node), can_(node_) {
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    const vcnl4040::SensorConfig& config = sensors[i];
    auto& bus = buses_[config.bus_path];
    if (!bus) bus = std::make_unique<SimI2cBus>();
    std::optional<std::pair<std::uint8_t, std::uint8_t>> mux;
    if (config.mux) {
      bus->add_mux(config.mux->address);  // false when a previous sensor added it
      mux = std::make_pair(config.mux->address, config.mux->channel);
    }
    sensors_.push_back(&bus->add_sensor(mux, i));
  }
}

void SimBoard::advance_to(std::chrono::nanoseconds now) noexcept {
  node_.set_regulators_powered(valve_enable_.value());
  for (auto& [path, bus] : buses_) bus->advance_to(now, *plant_);
  can_.advance_to(now, *plant_);
}

SimI2cBus& SimBoard::i2c(const std::string& bus_path) {
  const auto it = buses_.find(bus_path);
  if (it == buses_.end()) throw std::invalid_argument("no simulated I2C bus " + bus_path);
  return *it->second;
}

vcnl4040::Vcnl4040Array::BusProvider SimBoard::bus_provider() {
  return [this](const std::string& bus_path) -> I2cBus& { return i2c(bus_path); };
}

}  // namespace rispa::drivers::sim
