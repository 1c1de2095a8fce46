#include "drivers/sim/sim_i2c_bus.hpp"

#include "drivers/vcnl4040/registers.hpp"

namespace rispa::drivers::sim {

bool SimI2cBus::add_mux(std::uint8_t address) {
  if (find_mux(address) != nullptr || address == vcnl4040::kAddress) return false;
  muxes_.push_back({address, 0});
  return true;
}

SimVcnl4040& SimI2cBus::add_sensor(std::optional<std::pair<std::uint8_t, std::uint8_t>> mux,
                                   std::size_t plant_channel) {
  sensors_.push_back({std::make_unique<SimVcnl4040>(plant_channel), mux});
  return *sensors_.back().device;
}

void SimI2cBus::set_nack_rate(double rate, std::uint64_t seed) noexcept {
  nack_rate_ = rate;
  rng_state_ = seed;
}

bool SimI2cBus::fault_nack() noexcept {
  if (nack_next_ > 0) {
    if (nack_skip_ > 0) {
      --nack_skip_;
    } else {
      --nack_next_;
      return true;
    }
  }
  if (nack_rate_ <= 0.0) return false;
  // splitmix64: deterministic, so a rate-based test sees the same sequence every run.
  std::uint64_t z = (rng_state_ += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53 < nack_rate_;
}

SimI2cBus::Mux* SimI2cBus::find_mux(std::uint8_t address) noexcept {
  for (Mux& m : muxes_) {
    if (m.address == address) return &m;
  }
  return nullptr;
}

void SimI2cBus::set_mux_failed(std::uint8_t address, bool failed) noexcept {
  if (Mux* m = find_mux(address)) m->failed = failed;
}

std::uint8_t SimI2cBus::mux_control(std::uint8_t address) const noexcept {
  for (const Mux& m : muxes_) {
    if (m.address == address) return m.control;
  }
  return 0;
}

SimI2cBus::Route SimI2cBus::route(std::uint8_t address, SimVcnl4040*& device) noexcept {
  if (address != vcnl4040::kAddress) return Route::none;
  int answering = 0;
  for (Attached& a : sensors_) {
    bool connected = true;
    if (a.mux) {
      const Mux* m = find_mux(a.mux->first);
      connected = m != nullptr && (m->control & (1U << a.mux->second)) != 0;
    }
    if (connected && a.device->acknowledges()) {
      device = a.device.get();
      ++answering;
    }
  }
  // Two parts answering the same address garble the data: the master sees a NACK or nonsense.
  return answering == 0 ? Route::none : answering == 1 ? Route::found : Route::conflict;
}

IoStatus SimI2cBus::write_byte(std::uint8_t address, std::uint8_t value) noexcept {
  ++transfers_;
  if (fault_nack()) return IoStatus::data_nack;
  if (Mux* m = find_mux(address)) {
    if (m->failed) return IoStatus::address_nack;
    ++mux_writes_;
    m->control = value;
    return IoStatus::ok;
  }
  SimVcnl4040* device = nullptr;
  // The VCNL4040 has no register-less transfers: it NACKs the data byte.
  return route(address, device) == Route::none ? IoStatus::address_nack : IoStatus::data_nack;
}

IoResult<std::uint8_t> SimI2cBus::read_byte(std::uint8_t address) noexcept {
  ++transfers_;
  if (fault_nack()) return {IoStatus::data_nack, 0};
  if (const Mux* m = find_mux(address))
    return {m->failed ? IoStatus::address_nack : IoStatus::ok, m->failed ? std::uint8_t{0} : m->control};
  SimVcnl4040* device = nullptr;
  return {route(address, device) == Route::none ? IoStatus::address_nack : IoStatus::data_nack, 0};
}

IoStatus SimI2cBus::write_word(std::uint8_t address, std::uint8_t reg, std::uint16_t value) noexcept {
  ++transfers_;
  if (fault_nack()) return IoStatus::data_nack;
  // The TCA9548A takes one byte; a second data byte is not acknowledged.
  if (find_mux(address) != nullptr) return IoStatus::data_nack;
  SimVcnl4040* device = nullptr;
  switch (route(address, device)) {
    case Route::none:
      return IoStatus::address_nack;
    case Route::conflict:
      return IoStatus::data_nack;
    case Route::found:
      return device->write_word(reg, value);
  }
  return IoStatus::other;
}

IoResult<std::uint16_t> SimI2cBus::read_word(std::uint8_t address, std::uint8_t reg) noexcept {
  ++transfers_;
  if (fault_nack()) return {IoStatus::data_nack, 0};
  if (find_mux(address) != nullptr) return {IoStatus::data_nack, 0};
  SimVcnl4040* device = nullptr;
  switch (route(address, device)) {
    case Route::none:
      return {IoStatus::address_nack, 0};
    case Route::conflict:
      return {IoStatus::data_nack, 0};
    case Route::found:
      return device->read_word(reg);
  }
  return {IoStatus::other, 0};
}

void SimI2cBus::advance_to(std::chrono::nanoseconds now, PlantPort& plant) noexcept {
  for (Attached& a : sensors_) a.device->advance_to(now, plant);
}

}  // namespace rispa::drivers::sim
