#include "drivers/vcnl4040/vcnl4040_array.hpp"

#include <array>
#include <cstdio>
#include <stdexcept>
#include <utility>

namespace rispa::drivers::vcnl4040 {

Vcnl4040Array::Vcnl4040Array(std::vector<SensorConfig> configs, const BusProvider& buses) {
  if (auto error = validate(configs)) throw std::invalid_argument(*error);
  std::map<std::pair<std::string, std::uint8_t>, tca9548a::Tca9548a*> muxes_by_slot;
  for (SensorConfig& config : configs) {
    I2cBus& bus = buses(config.bus_path);
    tca9548a::Tca9548a* mux = nullptr;
    if (config.mux) {
      const auto key = std::make_pair(config.bus_path, config.mux->address);
      if (auto it = muxes_by_slot.find(key); it != muxes_by_slot.end()) {
        mux = it->second;
      } else {
        auto& shared = mux_buses_[config.bus_path];
        if (!shared) shared = std::make_unique<tca9548a::MuxBus>();
        muxes_.push_back(std::make_unique<tca9548a::Tca9548a>(bus, config.mux->address, *shared));
        mux = muxes_.back().get();
        muxes_by_slot.emplace(key, mux);
      }
    }
    sensors_.push_back(std::make_unique<Vcnl4040>(std::move(config), bus, mux));
  }
}

std::vector<SensorStatus> Vcnl4040Array::init() {
  std::vector<SensorStatus> statuses;
  statuses.reserve(sensors_.size());
  for (auto& sensor : sensors_) statuses.push_back(sensor->init());
  return statuses;
}

void Vcnl4040Array::read(std::span<RangeReading> out) noexcept {
  const std::size_t n = out.size() < sensors_.size() ? out.size() : sensors_.size();
  for (std::size_t i = 0; i < n; ++i) out[i] = sensors_[i]->collect();
}

std::string Vcnl4040Array::status() const {
  std::string text;
  for (const auto& sensor : sensors_) text += sensor->status() + "\n";
  for (const auto& mux : muxes_) {
    std::array<char, 96> line{};
    std::snprintf(line.data(), line.size(), "tca9548a 0x%02x: select writes %llu, errors %llu\n",
                  unsigned{mux->address()}, static_cast<unsigned long long>(mux->select_writes()),
                  static_cast<unsigned long long>(mux->errors()));
    text += line.data();
  }
  return text;
}

}  // namespace rispa::drivers::vcnl4040
