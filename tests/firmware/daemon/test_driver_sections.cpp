// [[sensor]], [valve_node] and [gpio] are read straight into the drivers' configuration structs: a key left
// out takes the driver's own default, and every driver setting is reachable from the file.

#include <catch2/catch.hpp>
#include <fstream>
#include <sstream>
#include <string>

#include "drivers/gpio/config.hpp"
#include "drivers/valve_node/config.hpp"
#include "drivers/vcnl4040/config.hpp"
#include "rispa/config/section_reader.hpp"
#include "rispa/daemon/configuration.hpp"

namespace {

namespace vcnl = rispa::drivers::vcnl4040;

std::string sim_toml() {
  std::ifstream in(std::string(RISPA_SOURCE_DIR) + "/config/sim.toml");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// `text` with `lines` inserted after the first line that starts with `header`.
std::string with_keys(std::string text, const std::string& header, const std::string& lines) {
  const auto at = text.find("\n" + header);
  REQUIRE(at != std::string::npos);
  const auto end = text.find('\n', at + 1);
  return text.insert(end + 1, lines);
}

std::string without_line(std::string text, const std::string& line) {
  const auto at = text.find(line + "\n");
  REQUIRE(at != std::string::npos);
  return text.erase(at, line.size() + 1);
}

rispa::daemon::Configuration load(const std::string& text) {
  return rispa::daemon::load_configuration_text(text, "rig.toml");
}

}  // namespace

TEST_CASE("driver sections: a key left out takes the driver's default", "[daemon][config]") {
  const auto configuration = load(without_line(sim_toml(), "heartbeat_timeout_ms = 300"));
  const rispa::drivers::valve_node::ValveNodeConfig node_default;
  const auto& node = configuration.daemon.valve_node;
  CHECK(node.heartbeat_timeout_ms == node_default.heartbeat_timeout_ms);
  CHECK(node.feedback_timeout_ms == node_default.feedback_timeout_ms);
  CHECK(node.recovery_periods == node_default.recovery_periods);
  CHECK(node.node_rpdo_timeout_ms == node_default.node_rpdo_timeout_ms);
  CHECK(node.stuck_open_margin_kpa == node_default.stuck_open_margin_kpa);
  CHECK(node.stuck_open_window_periods == node_default.stuck_open_window_periods);
  CHECK(node.channel_count == configuration.hcs_count());

  const vcnl::SensorConfig sensor_default;
  REQUIRE(configuration.daemon.sensors.size() == configuration.hcs_count());
  for (std::size_t i = 0; i < configuration.daemon.sensors.size(); ++i) {
    const auto& sensor = configuration.daemon.sensors[i];
    INFO(sensor.name);
    CHECK(sensor.name == "hcs" + std::to_string(i + 1));
    CHECK(sensor.persistence == sensor_default.persistence);
    CHECK(sensor.smart_persistence == sensor_default.smart_persistence);
    CHECK(sensor.output_16bit == sensor_default.output_16bit);
    CHECK(sensor.multi_pulse == sensor_default.multi_pulse);
  }
  const rispa::drivers::gpio::GpioConfig gpio_default;
  CHECK(configuration.daemon.gpio.consumer == gpio_default.consumer);
  CHECK(configuration.daemon.gpio.estop.active_low == gpio_default.estop.active_low);
  CHECK(configuration.daemon.gpio.estop_pull_up == gpio_default.estop_pull_up);
}

TEST_CASE("driver sections: every driver setting is reachable from the file", "[daemon][config]") {
  std::string text = sim_toml();
  text = with_keys(text, "[valve_node]",
                   "recovery_periods = 7\nnode_rpdo_timeout_ms = 80\nstuck_open_window_periods = 30\n");
  text = with_keys(text, "[gpio]", "consumer = \"rig-a\"\nvalve_enable_active_low = true\n");
  text = with_keys(text, "[[sensor]]", "persistence = 3\nsmart_persistence = true\n");
  const auto configuration = load(text);
  const auto& node = configuration.daemon.valve_node;
  CHECK(node.recovery_periods == 7);
  CHECK(node.node_rpdo_timeout_ms == 80);
  CHECK(node.stuck_open_window_periods == 30);
  CHECK(node.interface == "vcan0");
  CHECK(node.heartbeat_timeout_ms == 300);
  CHECK(configuration.daemon.gpio.consumer == "rig-a");
  CHECK(configuration.daemon.gpio.valve_enable.active_low);
  CHECK(configuration.daemon.gpio.valve_enable.offset == 17);
  REQUIRE(configuration.daemon.gpio.status_led.has_value());
  CHECK(configuration.daemon.gpio.status_led->offset == 22);
  const auto& first = configuration.daemon.sensors.at(0);
  CHECK(first.persistence == vcnl::Persistence::p3);
  CHECK(first.smart_persistence);
  CHECK(first.bus_path == "/dev/i2c-1");
  REQUIRE(first.mux.has_value());
  CHECK(first.mux->address == 0x70);
  CHECK(first.mux->channel == 0);
  CHECK(first.led_current == vcnl::LedCurrent::ma50);
  CHECK(first.integration_time == vcnl::IntegrationTime::t1);
  CHECK(configuration.daemon.sensors.at(1).persistence == vcnl::Persistence::p1);
}

TEST_CASE("driver sections: a register field outside its codes names the key and lists the codes",
          "[daemon][config]") {
  const auto fails_with = [](const std::string& text, const std::string& key, const std::string& words) {
    try {
      (void)load(text);
    } catch (const rispa::config::ConfigError& error) {
      INFO(error.what());
      CHECK(error.key() == key);
      CHECK(std::string(error.what()).find(words) != std::string::npos);
      return;
    }
    FAIL("accepted: " << key);
  };
  const std::string text = sim_toml();
  fails_with(with_keys(text, "[[sensor]]", "persistence = 5\n"), "sensor[1].persistence", "5");
  std::string led = text;
  led.replace(led.find("led_current_ma = 50"), 19, "led_current_ma = 60");
  fails_with(led, "sensor[1].led_current_ma", "50, 75, 100, 120, 140, 160, 180, 200");
  fails_with(with_keys(text, "[valve_node]", "node_rpdo_timeout_ms = 5000\n"),
             "valve_node.node_rpdo_timeout_ms", "");
  fails_with(with_keys(text, "[gpio]", "consumer = \"\"\n"), "gpio.consumer", "1 to 31 characters");
}
