#pragma once
// A simulated GPIO line: outputs remember their logical value; inputs are driven by the test or
// the simulation (an e-stop press), and each change queues one edge event.
#include <cstdint>

#include "drivers/hal/gpio.hpp"

namespace rispa::drivers::sim {

class SimGpioLine final : public GpioLine {
 public:
  explicit SimGpioLine(bool initial_active = false) noexcept : value_(initial_active) {}

  IoStatus set_value(bool active) noexcept override;
  IoResult<bool> get_value() noexcept override {
    return {fail_ ? IoStatus::no_device : IoStatus::ok, value_};
  }
  IoResult<std::uint32_t> drain_edge_events() noexcept override;

  // Input side: drive the (logical) level, e.g. press(true) on the e-stop.
  void drive(bool active) noexcept;
  // Fault: every call fails (the chip went away).
  void set_failed(bool failed) noexcept { fail_ = failed; }
  [[nodiscard]] bool value() const noexcept { return value_; }
  [[nodiscard]] std::uint64_t writes() const noexcept { return writes_; }

 private:
  bool value_;
  bool fail_ = false;
  std::uint32_t pending_edges_ = 0;
  std::uint64_t writes_ = 0;
};

}  // namespace rispa::drivers::sim
