#pragma once
// Where the kernel checks find their devices. scripts/kernel-test runs them inside the qemu guest
// with RISPA_KERNEL_GUEST=1, where a missing device is a failure (the guest's init created it).
// Run anywhere else (a machine with vcan0 and i2c-stub loaded by hand), a missing device skips.
//   RISPA_I2C_BUS  default /dev/i2c-0   (i2c-stub chip_addr=0x60,0x70)
//   RISPA_CAN_IF   default vcan0
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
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

}  // namespace rispa::kernel_checks
