// Digital lines over simulated GPIO lines: valve enable, e-stop press within one period, fail-safe
// on a failed line.
#include <catch2/catch.hpp>

#include "drivers/gpio/board_lines.hpp"
#include "drivers/gpio/config.hpp"
#include "drivers/sim/sim_gpio_line.hpp"

using namespace rispa::drivers;

TEST_CASE("valve_enable and the status LED follow their commands") {
  sim::SimGpioLine enable(false), estop(false), led(false);
  gpio::BoardLines lines(enable, estop, &led);
  CHECK(lines.set_valve_enable(true) == IoStatus::ok);
  CHECK(enable.value());
  CHECK(lines.set_status_led(true) == IoStatus::ok);
  CHECK(led.value());
  CHECK(lines.set_valve_enable(false) == IoStatus::ok);
  CHECK_FALSE(enable.value());
  CHECK(lines.status().find("valve_enable off") != std::string::npos);
  gpio::BoardLines no_led(enable, estop, nullptr);
  CHECK(no_led.set_status_led(true) == IoStatus::ok);
}

TEST_CASE("an e-stop press trips in the next poll - even if released within the period") {
  sim::SimGpioLine enable(false), estop(false);
  gpio::BoardLines lines(enable, estop, nullptr);
  CHECK_FALSE(lines.poll_estop().trip());
  estop.drive(true);
  EstopState s = lines.poll_estop();
  CHECK(s.pressed);
  CHECK(s.edge_events == 1);
  CHECK(s.trip());
  // Held: still tripping.
  CHECK(lines.poll_estop().trip());
  estop.drive(false);
  CHECK(lines.poll_estop().trip());  // the release edge
  CHECK_FALSE(lines.poll_estop().trip());
  // A short press between two polls.
  estop.drive(true);
  estop.drive(false);
  s = lines.poll_estop();
  CHECK_FALSE(s.pressed);
  CHECK(s.edge_events == 2);
  CHECK(s.trip());
}

TEST_CASE("a failed e-stop line reads as pressed") {
  sim::SimGpioLine enable(false), estop(false);
  gpio::BoardLines lines(enable, estop, nullptr);
  estop.set_failed(true);
  const EstopState s = lines.poll_estop();
  CHECK(s.pressed);
  CHECK(s.status == IoStatus::no_device);
  CHECK(s.trip());
  enable.set_failed(true);
  CHECK(lines.set_valve_enable(true) == IoStatus::no_device);
}

TEST_CASE("GPIO configuration validation") {
  gpio::GpioConfig c;
  CHECK_FALSE(c.validate());
  c.estop.offset = c.valve_enable.offset;
  CHECK(c.validate());
  c = {};
  c.status_led = gpio::LineConfig{c.estop.offset, false};
  CHECK(c.validate());
  c = {};
  c.consumer.clear();
  CHECK(c.validate());
}
