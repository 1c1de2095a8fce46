#pragma once
// GPIO configuration (plain struct; the firmware fills it from the TOML file).
#include <optional>
#include <string>

namespace rispa::drivers::gpio {

struct LineConfig {
  unsigned offset = 0;
  bool active_low = false;
};

struct GpioConfig {
  std::string chip = "gpiochip0";        // name, number or /dev/gpiochipN path (gpiod_chip_open_lookup)
  std::string consumer = "rispad";       // shown by gpioinfo
  LineConfig valve_enable{17, false};    // output, requested inactive (regulators unpowered = vent)
  LineConfig estop{27, true};            // input, edge events; active-low (button pulls to ground)
  bool estop_pull_up = true;             // request the internal pull-up bias
  std::optional<LineConfig> status_led;  // output, requested off

  // Empty when valid, otherwise the reason (duplicate offsets, empty names).
  [[nodiscard]] std::optional<std::string> validate() const;
};

}  // namespace rispa::drivers::gpio
