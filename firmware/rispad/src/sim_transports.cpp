#include "rispa/daemon/sim_transports.hpp"

namespace rispa::daemon {
namespace {

drivers::sim::ValveNodeSimConfig node_sim_config(const Configuration& configuration) {
  drivers::sim::ValveNodeSimConfig node;
  node.node_id = configuration.daemon.valve_node.node_id;
  node.channel_count = configuration.hcs_count();
  node.full_scale_kpa = configuration.daemon.valve_node.full_scale_kpa;
  return node;
}

std::unique_ptr<model::SimulatedPlant> make_plant(const Configuration& configuration) {
  const model::PlantConfiguration& plant = configuration.plant.value();
  return std::make_unique<model::SimulatedPlant>(plant.parameters, plant.realism);
}

}  // namespace

double PlantAdapter::proximity_counts(std::size_t channel, double gain_vs_reference) {
  const double r_m = plant_->state(channel)[model::kRadial];
  const double ideal = plant_->sensor_curve(channel).counts(r_m);
  // The plant's own reading is ideal + noise, rounded and saturated; keep its noise and rounding,
  // apply the gain to the ideal part (noise after the gain, as PlantPort asks).
  const double noise = static_cast<double>(plant_->sensor_counts(channel)) - ideal;
  return ideal * gain_vs_reference + noise;
}

void PlantAdapter::set_pressure_setpoint_kpa(std::size_t channel, double pressure_kpa) {
  if (channel >= plant_->hcs_count()) return;
  setpoints_pa_[channel] = pressure_kpa * 1e3;
  plant_->set_pressure_setpoints_pa(std::span<const double>(setpoints_pa_.data(), plant_->hcs_count()));
}

double PlantAdapter::outlet_pressure_kpa(std::size_t channel) {
  return plant_->regulator_pressure_pa(channel) * 1e-3;
}

SimTransports::SimTransports(const Configuration& configuration)
    : plant_(make_plant(configuration)),
      adapter_(*plant_),
      board_(configuration.daemon.sensors, node_sim_config(configuration), adapter_) {
  for (const auto& sensor : configuration.daemon.sensors) {
    routes_.push_back({&board_.i2c(sensor.bus_path),
                       sensor.mux ? std::optional<uint8_t>(sensor.mux->address) : std::nullopt});
  }
}

void SimTransports::advance(std::chrono::nanoseconds now, std::chrono::nanoseconds period) noexcept {
  // The node applies this period's set-points at `now`, the plant runs the period under them, then
  // the sensors sample and the node reports at the period's end, ready for the next read.
  board_.advance_to(now);
  plant_->advance(std::chrono::duration<double>(period).count());
  board_.advance_to(now + period);
  publish_rig();
}

void SimTransports::publish_rig() noexcept {
  for (std::size_t i = 0; i < routes_.size(); ++i) {
    rig_setpoints_[i].store(board_.node().setpoint_raw(i), std::memory_order_relaxed);
    rig_outputs_kpa_[i].store(board_.node().output_kpa(i), std::memory_order_relaxed);
  }
  rig_enable_.store(board_.valve_enable().value(), std::memory_order_relaxed);
}

std::vector<uint16_t> SimTransports::rig_setpoints_raw() const {
  std::vector<uint16_t> out;
  for (std::size_t i = 0; i < routes_.size(); ++i)
    out.push_back(rig_setpoints_[i].load(std::memory_order_relaxed));
  return out;
}

std::vector<double> SimTransports::rig_outputs_kpa() const {
  std::vector<double> out;
  for (std::size_t i = 0; i < routes_.size(); ++i)
    out.push_back(rig_outputs_kpa_[i].load(std::memory_order_relaxed));
  return out;
}

void SimTransports::begin_period() noexcept {
  SimFault fault = SimFault::clear;
  std::size_t hcs_index = 0;
  std::optional<double> running_program_t_s;
  if (program_status_ != nullptr && program_status_->state.get() == State::running) {
    running_program_t_s = program_status_->program_time_s.get();
  }
  if (fault_requests_.take(fault, hcs_index, running_program_t_s)) inject(fault, hcs_index);
  hold_requests_.take(plant_->hcs_count(),
                      [this](std::size_t i, double r_mm) { plant_->hold(i, r_mm * 1e-3); });
}

void SimTransports::inject(SimFault fault, std::size_t hcs_index) noexcept {
  namespace sim = drivers::sim;
  if (hcs_index >= routes_.size()) return;  // the command side checked the range
  const SensorRoute& route = routes_[hcs_index];
  sim::SimVcnl4040& sensor = board_.sensor(hcs_index);
  switch (fault) {
    case SimFault::clear:
      for (std::size_t i = 0; i < routes_.size(); ++i) {
        board_.sensor(i).set_faults({});
        if (routes_[i].mux_address) routes_[i].bus->set_mux_failed(*routes_[i].mux_address, false);
        board_.node().set_stuck_open(i, false);
      }
      board_.can().set_bus_off(false);
      board_.can().set_error_counters(0, 0);
      if (error_passive_) board_.can().set_error_passive(false);
      board_.node().set_heartbeat_lost(false);
      if (emcy_raised_) board_.node().raise_emcy(0, 0);
      board_.valve_enable().set_failed(false);
      if (estop_pressed_) board_.estop().drive(false);
      error_passive_ = emcy_raised_ = estop_pressed_ = false;
      break;
    case SimFault::sensor_nack:
      route.bus->inject_nack(3);
      break;
    case SimFault::sensor_disconnected:
      sensor.set_faults(sim::SensorFaults{false, true, false, false});
      break;
    case SimFault::sensor_stuck:
      sensor.set_faults(sim::SensorFaults{true, false, false, false});
      break;
    case SimFault::sensor_wrong_id:
      sensor.set_faults(sim::SensorFaults{false, false, true, false});
      break;
    case SimFault::sensor_saturated:
      sensor.set_faults(sim::SensorFaults{false, false, false, true});
      break;
    case SimFault::mux_error:
      if (route.mux_address) route.bus->set_mux_failed(*route.mux_address, true);
      break;
    case SimFault::can_bus_off:
      board_.can().set_bus_off(true);
      break;
    case SimFault::can_error_passive:
      board_.can().set_error_passive(true);
      error_passive_ = true;
      break;
    case SimFault::can_errors:
      board_.can().set_error_counters(100, 0);
      break;
    case SimFault::heartbeat_lost:
      board_.node().set_heartbeat_lost(true);
      break;
    case SimFault::node_reset:
      board_.node().reset();
      break;
    case SimFault::emcy:
      board_.node().raise_emcy(0x5000, 0x01);
      emcy_raised_ = true;
      break;
    case SimFault::missed_actuation:
      board_.can().inject_enobufs(2);
      break;
    case SimFault::enable_line_failed:
      board_.valve_enable().set_failed(true);
      break;
    case SimFault::estop:
      board_.estop().drive(true);
      estop_pressed_ = true;
      break;
    case SimFault::valve_stuck_open:
      board_.node().set_stuck_open(hcs_index, true);
      break;
  }
}

void SimTransports::truth(std::span<double> position_mm) const noexcept {
  for (std::size_t i = 0; i < position_mm.size() && i < plant_->hcs_count(); ++i) {
    position_mm[i] = plant_->state(i)[model::kRadial] * 1e3;
  }
}

}  // namespace rispa::daemon
