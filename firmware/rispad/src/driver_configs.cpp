#include "rispa/daemon/driver_configs.hpp"

#include <string>

namespace rispa::daemon {

namespace vcnl = drivers::vcnl4040;

vcnl::SensorConfig sensor_driver_config(const SensorConfig& in, std::string name) {
  vcnl::SensorConfig sensor;
  sensor.name = std::move(name);
  sensor.bus_path = "/dev/i2c-" + std::to_string(in.bus);
  if (in.mux_address) {
    sensor.mux = vcnl::MuxChannel{static_cast<uint8_t>(*in.mux_address), static_cast<uint8_t>(in.mux_channel)};
  }
  sensor.integration_time = static_cast<vcnl::IntegrationTime>(in.settings.integration_time_code);
  switch (in.settings.duty_denominator) {
    case 80: sensor.duty = vcnl::Duty::d1_80; break;
    case 160: sensor.duty = vcnl::Duty::d1_160; break;
    case 320: sensor.duty = vcnl::Duty::d1_320; break;
    default: sensor.duty = vcnl::Duty::d1_40; break;
  }
  static constexpr int kLedCurrents[] = {50, 75, 100, 120, 140, 160, 180, 200};
  for (uint8_t code = 0; code < 8; ++code) {
    if (kLedCurrents[code] == in.settings.led_current_ma) sensor.led_current = static_cast<vcnl::LedCurrent>(code);
  }
  switch (in.settings.multipulse) {
    case 2: sensor.multi_pulse = vcnl::MultiPulse::p2; break;
    case 4: sensor.multi_pulse = vcnl::MultiPulse::p4; break;
    case 8: sensor.multi_pulse = vcnl::MultiPulse::p8; break;
    default: sensor.multi_pulse = vcnl::MultiPulse::p1; break;
  }
  sensor.stuck_periods = static_cast<uint32_t>(in.stuck_periods);
  sensor.recovery_periods = static_cast<uint32_t>(in.recovery_periods);
  for (std::size_t k = 0; k < in.calibration.counts.size(); ++k) {
    sensor.calibration.push_back(vcnl::CalibrationPoint{in.calibration.counts[k], in.calibration.position_mm[k]});
  }
  return sensor;
}

std::vector<vcnl::SensorConfig> sensor_driver_configs(const Configuration& configuration) {
  std::vector<vcnl::SensorConfig> out;
  const auto& sensors = configuration.daemon.sensors;
  for (std::size_t i = 0; i < sensors.size(); ++i) out.push_back(sensor_driver_config(sensors[i], "hcs" + std::to_string(i + 1)));
  return out;
}

drivers::valve_node::ValveNodeConfig valve_node_driver_config(const Configuration& configuration) {
  const ValveNodeConfig& in = configuration.daemon.valve_node;
  drivers::valve_node::ValveNodeConfig node;
  node.interface = in.interface;
  node.node_id = static_cast<uint8_t>(in.node_id);
  node.channel_count = configuration.hcs_count();
  node.full_scale_kpa = in.full_scale_kpa;
  node.heartbeat_timeout_ms = static_cast<uint32_t>(in.heartbeat_timeout_ms);
  node.feedback_timeout_ms = static_cast<uint32_t>(in.feedback_timeout_ms);
  node.stuck_open_margin_kpa = in.stuck_open_margin_kpa;
  node.stuck_open_window_periods = static_cast<uint32_t>(in.stuck_open_window_periods);
  return node;
}

drivers::gpio::GpioConfig gpio_driver_config(const Configuration& configuration) {
  const GpioConfig& in = configuration.daemon.gpio;
  drivers::gpio::GpioConfig gpio;
  gpio.chip = in.chip;
  gpio.valve_enable = drivers::gpio::LineConfig{static_cast<unsigned>(in.valve_enable_line), in.valve_enable_active_low};
  gpio.estop = drivers::gpio::LineConfig{static_cast<unsigned>(in.estop_line), in.estop_active_low};
  gpio.estop_pull_up = in.estop_pull_up;
  if (in.status_line) gpio.status_led = drivers::gpio::LineConfig{static_cast<unsigned>(*in.status_line), false};
  return gpio;
}

}  // namespace rispa::daemon
