#pragma once
// One GPIO line through libgpiod 1.6 (v1 C API, the character device): outputs are requested
// with their safe default value, the e-stop input with both-edge events; all under one consumer
// name. Reads of edge events use the line's event fd without blocking.
#include <memory>
#include <string>

#include "drivers/gpio/config.hpp"
#include "drivers/hal/gpio.hpp"

struct gpiod_chip;
struct gpiod_line;

namespace rispa::drivers::linux_backend {

// An open chip; lines borrow it, so it must outlive them.
class LinuxGpioChip {
 public:
  // Throws std::system_error naming the chip on failure.
  explicit LinuxGpioChip(const std::string& name_or_path);
  ~LinuxGpioChip();
  LinuxGpioChip(const LinuxGpioChip&) = delete;
  LinuxGpioChip& operator=(const LinuxGpioChip&) = delete;
  LinuxGpioChip(LinuxGpioChip&&) = delete;
  LinuxGpioChip& operator=(LinuxGpioChip&&) = delete;
  [[nodiscard]] gpiod_chip* handle() const noexcept { return chip_; }

 private:
  gpiod_chip* chip_ = nullptr;
};

class LinuxGpioLine final : public GpioLine {
 public:
  // Throw std::system_error naming the line on failure (non-RT, at start-up).
  static std::unique_ptr<LinuxGpioLine> output(LinuxGpioChip& chip, const gpio::LineConfig& config,
                                               const std::string& consumer, bool initial_active);
  static std::unique_ptr<LinuxGpioLine> edge_input(LinuxGpioChip& chip, const gpio::LineConfig& config,
                                                   const std::string& consumer, bool pull_up);
  ~LinuxGpioLine() override;
  LinuxGpioLine(const LinuxGpioLine&) = delete;
  LinuxGpioLine& operator=(const LinuxGpioLine&) = delete;
  LinuxGpioLine(LinuxGpioLine&&) = delete;
  LinuxGpioLine& operator=(LinuxGpioLine&&) = delete;

  IoStatus set_value(bool active) noexcept override;
  IoResult<bool> get_value() noexcept override;
  IoResult<std::uint32_t> drain_edge_events() noexcept override;

 private:
  explicit LinuxGpioLine(gpiod_line* line) noexcept : line_(line) {}
  gpiod_line* line_;
};

// True when /dev/gpiochipN style lookup finds the chip (for tests that skip without one).
[[nodiscard]] bool gpio_chip_exists(const std::string& name_or_path) noexcept;

}  // namespace rispa::drivers::linux_backend
