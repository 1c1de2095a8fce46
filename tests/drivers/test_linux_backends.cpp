// The Linux backends on this machine: errors naming a missing device, and the GPIO lines where a
// chip exists (RISPA_GPIO_CHIP, default gpiochip0; skipped with the reason otherwise: Debian's
// kernel has no gpio-sim). The I2C and CAN backends against a real kernel are the kernel checks in
// tests/drivers/kernel/, run by scripts/kernel-test in Debian's kernel under qemu.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <string>
#include <system_error>

#include "../support/skip.hpp"
#include "drivers/gpio/config.hpp"
#include "drivers/linux/linux_can_socket.hpp"
#include "drivers/linux/linux_gpio_line.hpp"
#include "drivers/linux/linux_i2c_bus.hpp"

using namespace rispa::drivers;

namespace {
std::string gpio_chip() {
  const char* v = std::getenv("RISPA_GPIO_CHIP");
  return v != nullptr && *v != '\0' ? v : "gpiochip0";
}
}  // namespace

TEST_CASE("linux GPIO: lines requested with their safe defaults") {
  if (!linux_backend::gpio_chip_exists(gpio_chip()))
    rispa::testing::skip_test("GPIO chip " + gpio_chip() + " absent");
  linux_backend::LinuxGpioChip chip(gpio_chip());
  gpio::GpioConfig config;
  config.valve_enable.offset = 0;
  config.estop.offset = 1;
  auto enable = linux_backend::LinuxGpioLine::output(chip, config.valve_enable, config.consumer, false);
  CHECK_FALSE(enable->get_value().value);
  CHECK(enable->set_value(true) == IoStatus::ok);
  auto estop = linux_backend::LinuxGpioLine::edge_input(chip, config.estop, config.consumer, true);
  CHECK(estop->drain_edge_events().ok());
}

TEST_CASE("linux backends report a missing device with its name") {
  try {
    linux_backend::LinuxI2cBus bus("/dev/i2c-does-not-exist");
    FAIL("no exception");
  } catch (const std::system_error& e) {
    CHECK(std::string(e.what()).find("/dev/i2c-does-not-exist") != std::string::npos);
  }
  CHECK_FALSE(linux_backend::can_interface_exists("nocan7"));
  CHECK_THROWS_AS(linux_backend::LinuxCanSocket("nocan7", {}, 0), std::system_error);
  CHECK_FALSE(linux_backend::gpio_chip_exists("/dev/gpiochip-does-not-exist"));
}
