#pragma once
// Where the kernel checks find their devices. scripts/kernel-test runs them inside the qemu guest
// with RISPA_KERNEL_GUEST=1, where a missing device is a failure (the guest's init created it).
// Run anywhere else (a machine with vcan0 and i2c-stub loaded by hand), a missing device skips.
//   RISPA_I2C_BUS  default /dev/i2c-0   (i2c-stub chip_addr=0x60,0x70)
//   RISPA_CAN_IF   default vcan0
//   RISPA_GPIO_CHIP, RISPA_GPIO_SIM_SYSFS   a gpio-sim chip and its platform device's sysfs directory
//                  (.../gpio-sim.N/gpiochipM, with sim_gpioK/value and pull); no defaults
//   RISPA_GPIO_SIM_UNAVAILABLE   set by the guest when gpio-sim could not be built or loaded: the
//                  reason, and the GPIO checks skip with it
//   RISPA_CONFIG   the daemon's simulated-rig configuration (default: the source tree's config/sim.toml)
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "../../support/skip.hpp"
#include "drivers/linux/linux_can_socket.hpp"

namespace rispa::kernel_checks {

inline std::string env_or(const char* name, const char* fallback) {
  const char* value = std::getenv(name);
  return value != nullptr && *value != '\0' ? value : fallback;
}
inline std::string i2c_bus_path() { return env_or("RISPA_I2C_BUS", "/dev/i2c-0"); }
inline std::string can_interface() { return env_or("RISPA_CAN_IF", "vcan0"); }
inline bool in_guest() { return env_or("RISPA_KERNEL_GUEST", "0") == "1"; }

inline void missing(const std::string& what) {
  if (in_guest()) FAIL(what << " is missing in the kernel-test guest");
  rispa::testing::skip_test(what);
}

inline void require_i2c() {
  if (!std::filesystem::exists(i2c_bus_path())) {
    missing(i2c_bus_path() + " absent (needs i2c-dev and i2c-stub chip_addr=0x60,0x70)");
  }
}
inline void require_can() {
  if (!drivers::linux_backend::can_interface_exists(can_interface())) {
    missing("CAN interface " + can_interface() + " absent (ip link add dev vcan0 type vcan)");
  }
}

// The gpio-sim chip the guest created (lines named as config/sim.toml numbers them).
inline std::string gpio_chip() { return env_or("RISPA_GPIO_CHIP", ""); }
inline std::string gpio_sim_line_file(unsigned offset, const char* attribute) {
  return env_or("RISPA_GPIO_SIM_SYSFS", "") + "/sim_gpio" + std::to_string(offset) + "/" + attribute;
}
inline void require_gpio_sim() {
  const std::string unavailable = env_or("RISPA_GPIO_SIM_UNAVAILABLE", "");
  // Not a failure in the guest either: the module is built from Debian's sources on the host, and
  // a host without them (no linux-headers, no package registry) cannot have it.
  if (!unavailable.empty()) rispa::testing::skip_test("gpio-sim unavailable: " + unavailable);
  if (gpio_chip().empty() || !std::filesystem::exists(gpio_sim_line_file(0, "value"))) {
    missing("gpio-sim chip (RISPA_GPIO_CHIP '" + gpio_chip() + "', RISPA_GPIO_SIM_SYSFS '" +
            env_or("RISPA_GPIO_SIM_SYSFS", "") + "')");
  }
}
// The line's physical level as gpio-sim holds it: an output's driven value, an input's pull.
inline int gpio_sim_level(unsigned offset) {
  std::ifstream file(gpio_sim_line_file(offset, "value"));
  int level = -1;
  file >> level;
  return level;
}
// Pulls an input line up or down, as a button or a wire to ground would; gpio-sim raises the edge
// event on the requested line when its level changes.
inline void gpio_sim_pull(unsigned offset, bool up) {
  std::ofstream file(gpio_sim_line_file(offset, "pull"));
  file << (up ? "pull-up" : "pull-down");
  file.close();
  REQUIRE(file.good());
}

}  // namespace rispa::kernel_checks
