#include "rispa/daemon/device_hardware.hpp"

namespace rispa::daemon {

DeviceHardware::DeviceHardware(const Configuration& configuration, std::unique_ptr<Transports> transports)
    : transports_(std::move(transports)),
      sensors_(configuration.daemon.sensors, transports_->bus_provider()),
      valves_(configuration.daemon.valve_node, transports_->can()),
      lines_(transports_->valve_enable(), transports_->estop(), transports_->status_led()),
      readings_(configuration.hcs_count()),
      vent_kpa_(configuration.hcs_count(), 0.0) {}

std::vector<std::string> DeviceHardware::initialise(std::chrono::nanoseconds now) {
  std::vector<std::string> problems;
  if (lines_.set_valve_enable(false) != drivers::IoStatus::ok)
    problems.emplace_back("valve_enable: cannot drive the line low");
  const auto statuses = sensors_.init();
  for (std::size_t i = 0; i < statuses.size(); ++i) {
    if (statuses[i] != drivers::SensorStatus::ok && statuses[i] != drivers::SensorStatus::recovering) {
      problems.push_back("sensor hcs" + std::to_string(i + 1) + ": " +
                         std::string(drivers::to_string(statuses[i])));
    }
  }
  const drivers::IoStatus start = valves_.start(now);
  if (start != drivers::IoStatus::ok) {
    problems.push_back("valve node: NMT start failed: " + std::string(drivers::to_string(start)));
  }
  return problems;
}

void DeviceHardware::read(std::chrono::nanoseconds now, Measurement& out) noexcept {
  transports_->begin_period();
  out.hcs_count = readings_.size();
  sensors_.read(readings_);
  out.link = valves_.poll(now);
  for (std::size_t i = 0; i < readings_.size(); ++i) {
    out.position_mm[i] = readings_[i].distance_mm;
    out.counts[i] = readings_[i].counts;
    out.sensor[i] = readings_[i].status;
    const drivers::PressureFeedback feedback = valves_.feedback(i);
    out.pressure_kpa[i] = feedback.pressure_kpa;
    out.channel[i] = feedback.status;
  }
  out.estop = lines_.poll_estop();
  out.can_tx_enobufs = valves_.tx_enobufs();
}

bool DeviceHardware::write(std::span<const double> pressure_kpa, bool valve_enable,
                           std::chrono::nanoseconds now) noexcept {
  // Set-points first, then the enable line: powering the regulators with a stale set-point queued
  // would apply it for a moment.
  const drivers::WriteStatus sent = valves_.write_setpoints(pressure_kpa, now);
  const drivers::IoStatus enable = lines_.set_valve_enable(valve_enable);
  status_led_ = !status_led_;  // heartbeat LED: toggles every period while the loop runs
  (void)lines_.set_status_led(status_led_);
  return sent == drivers::WriteStatus::ok && enable == drivers::IoStatus::ok;
}

void DeviceHardware::advance(std::chrono::nanoseconds now, std::chrono::nanoseconds period) noexcept {
  transports_->advance(now, period);
}

void DeviceHardware::vent_now(std::chrono::nanoseconds now) noexcept {
  (void)valves_.write_setpoints(vent_kpa_, now);
  (void)lines_.set_valve_enable(false);
}

void DeviceHardware::stop() noexcept { (void)valves_.stop(); }

std::string DeviceHardware::status() const {
  return "sensors: " + sensors_.status() + "\nvalve node: " + valves_.status() +
         "\nlines: " + lines_.status();
}

}  // namespace rispa::daemon
