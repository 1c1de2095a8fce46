#pragma once
// TCA9548A 1-to-8 I2C switch: one control byte, bit n connects channel n. The selected channel is
// cached so a period with several sensors on one channel writes it once; any error (on the mux or
// on a device behind it) invalidates the cache so the next access selects again.
// Several muxes on one bus share a MuxBus so that switching to another mux first disconnects the
// previous one (all sensors answer 0x60).
#include <cstdint>

#include "drivers/hal/counter.hpp"
#include "drivers/hal/i2c.hpp"

namespace rispa::drivers::tca9548a {

class Tca9548a;

// Which mux on one bus currently has a channel connected.
struct MuxBus {
  Tca9548a* active = nullptr;
};

class Tca9548a {
 public:
  Tca9548a(I2cBus& bus, std::uint8_t address, MuxBus& shared) noexcept
      : device_(bus, address), shared_(&shared) {}

  // Connects exactly `channel` (0..7); verifies the control register by reading it back after
  // every write. Returns ok without bus traffic when already selected.
  IoStatus select(std::uint8_t channel) noexcept;
  // Disconnects every channel (control byte 0).
  IoStatus deselect() noexcept;
  // Forget the cached selection (after an error on a device behind the mux).
  void invalidate() noexcept { selected_ = kNone; }

  [[nodiscard]] std::uint8_t address() const noexcept { return device_.address(); }
  [[nodiscard]] std::uint64_t select_writes() const noexcept { return select_writes_.get(); }
  [[nodiscard]] std::uint64_t errors() const noexcept { return errors_.get(); }

  [[nodiscard]] static constexpr std::uint8_t control_byte(std::uint8_t channel) noexcept {
    return static_cast<std::uint8_t>(1U << (channel & 0x7U));
  }

 private:
  static constexpr std::uint8_t kNone = 0xFF;
  IoStatus write_control(std::uint8_t value) noexcept;

  I2cDevice device_;
  MuxBus* shared_;
  std::uint8_t selected_ = kNone;  // channel, 0x08 for "all off", kNone for unknown
  Counter select_writes_;
  Counter errors_;
};

}  // namespace rispa::drivers::tca9548a
