// The libgpiod backend against gpio-sim in a real kernel, through rispad's own start-up path
// (LinuxTransports opens the chip and requests the lines as the configuration says) and the board
// lines driver. gpio-sim's sysfs shows each line's physical level: an output's driven value, and
// the pull that stands in for the e-stop button (pull-down = pressed on the active-low input).
// The lines are config/sim.toml's: valve_enable 17, e-stop 27 (active low, pull-up), status 22.
#include <catch2/catch.hpp>
#include <string>
#include <system_error>

#include "drivers/gpio/board_lines.hpp"
#include "guest_environment.hpp"
#include "guest_gpio_rig.hpp"
#include "rispa/daemon/linux_transports.hpp"

using namespace rispa::drivers;
using rispa::daemon::LinuxTransports;
using namespace rispa::kernel_checks;

TEST_CASE("gpio: rispad's lines requested on gpio-sim with valve_enable and status low until driven") {
  require_gpio_sim();
  gpio_sim_pull(kEstopLine, true);  // released
  const auto configuration = gpio_configuration();
  LinuxTransports transports(configuration);
  // The request itself sets the safe value: the line never shows anything else.
  CHECK(gpio_sim_level(kValveEnableLine) == 0);
  CHECK(gpio_sim_level(kStatusLine) == 0);
  gpio::BoardLines lines(transports.valve_enable(), transports.estop(), transports.status_led());
  REQUIRE(lines.set_valve_enable(true) == IoStatus::ok);
  CHECK(gpio_sim_level(kValveEnableLine) == 1);
  REQUIRE(lines.set_valve_enable(false) == IoStatus::ok);
  CHECK(gpio_sim_level(kValveEnableLine) == 0);
  REQUIRE(lines.set_status_led(true) == IoStatus::ok);
  CHECK(gpio_sim_level(kStatusLine) == 1);
  CHECK(gpio_sim_level(kValveEnableLine) == 0);
  REQUIRE(lines.set_status_led(false) == IoStatus::ok);
  CHECK(gpio_sim_level(kStatusLine) == 0);
  CHECK(lines.status().find("valve_enable off") != std::string::npos);
}

TEST_CASE("gpio: valve_enable_active_low inverts the physical level") {
  require_gpio_sim();
  gpio_sim_pull(kEstopLine, true);
  auto configuration = gpio_configuration();
  configuration.daemon.gpio.valve_enable.active_low = true;
  LinuxTransports transports(configuration);
  CHECK(gpio_sim_level(kValveEnableLine) == 1);  // inactive = high on an active-low line
  REQUIRE(transports.valve_enable().set_value(true) == IoStatus::ok);
  CHECK(gpio_sim_level(kValveEnableLine) == 0);
}

TEST_CASE("gpio: e-stop level and edges as the board lines driver polls them") {
  require_gpio_sim();
  gpio_sim_pull(kEstopLine, true);
  const auto configuration = gpio_configuration();
  LinuxTransports transports(configuration);
  gpio::BoardLines lines(transports.valve_enable(), transports.estop(), transports.status_led());
  (void)lines.poll_estop();  // whatever the request itself raised

  EstopState released = lines.poll_estop();
  CHECK(released.status == IoStatus::ok);
  CHECK_FALSE(released.pressed);
  CHECK(released.edge_events == 0);
  CHECK_FALSE(released.trip());

  gpio_sim_pull(kEstopLine, false);  // the button pulls the line to ground
  const EstopState pressed = lines.poll_estop();
  CHECK(pressed.status == IoStatus::ok);
  CHECK(pressed.pressed);
  CHECK(pressed.edge_events == 1);
  CHECK(pressed.trip());

  // Pressed and released between two polls: the level is back, the edges still trip.
  gpio_sim_pull(kEstopLine, true);
  (void)lines.poll_estop();
  gpio_sim_pull(kEstopLine, false);
  gpio_sim_pull(kEstopLine, true);
  const EstopState bounced = lines.poll_estop();
  CHECK(bounced.status == IoStatus::ok);
  CHECK_FALSE(bounced.pressed);
  CHECK(bounced.edge_events == 2);
  CHECK(bounced.trip());
  CHECK(lines.status().find("estop released, estop edges 4") != std::string::npos);
}

TEST_CASE("gpio: a missing chip or a line the chip lacks or a line in use is refused at start") {
  require_gpio_sim();
  gpio_sim_pull(kEstopLine, true);
  auto configuration = gpio_configuration();
  SECTION("missing chip") {
    configuration.daemon.gpio.chip = "gpio-sim-absent";
    REQUIRE_THROWS_AS(LinuxTransports(configuration), std::system_error);
    CHECK_THROWS_WITH(LinuxTransports(configuration), Catch::Contains("GPIO chip gpio-sim-absent"));
  }
  SECTION("line beyond the chip's lines") {
    configuration.daemon.gpio.estop.offset = rispa::kernel_checks::kSimLineCount;
    const std::string expected = "GPIO line " + std::to_string(rispa::kernel_checks::kSimLineCount) + " of " +
                                 rispa::kernel_checks::gpio_chip();
    CHECK_THROWS_WITH(LinuxTransports(configuration), Catch::Contains(expected) && Catch::Contains("lines"));
    // The failed start left valve_enable as it was: low.
    CHECK(gpio_sim_level(kValveEnableLine) == 0);
  }
  SECTION("valve_enable already requested (a second rispad)") {
    LinuxTransports first(configuration);
    CHECK_THROWS_WITH(LinuxTransports(configuration),
                      Catch::Contains("line " + std::to_string(kValveEnableLine)) && Catch::Contains("busy"));
  }
}
