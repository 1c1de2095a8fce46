#include "rispa/daemon/sim_transports.hpp"

#include "rispa/daemon/driver_configs.hpp"

namespace rispa::daemon {
namespace {

drivers::sim::ValveNodeSimConfig node_sim_config(const Configuration& configuration) {
  drivers::sim::ValveNodeSimConfig node;
  node.node_id = static_cast<uint8_t>(configuration.daemon.valve_node.node_id);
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
  const double ideal = plant_->sensor_curve().counts(r_m);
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

double PlantAdapter::outlet_pressure_kpa(std::size_t channel) { return plant_->regulator_pressure_pa(channel) * 1e-3; }

SimTransports::SimTransports(const Configuration& configuration)
    : plant_(make_plant(configuration)),
      adapter_(*plant_),
      board_(sensor_driver_configs(configuration), node_sim_config(configuration), adapter_) {}

void SimTransports::advance(std::chrono::nanoseconds now, std::chrono::nanoseconds period) noexcept {
  // The node applies this period's set-points at `now`, the plant runs the period under them, then
  // the sensors sample and the node reports at the period's end, ready for the next read.
  board_.advance_to(now);
  plant_->advance(std::chrono::duration<double>(period).count());
  board_.advance_to(now + period);
}

void SimTransports::truth(std::span<double> position_mm) const noexcept {
  for (std::size_t i = 0; i < position_mm.size() && i < plant_->hcs_count(); ++i) {
    position_mm[i] = plant_->state(i)[model::kRadial] * 1e3;
  }
}

}  // namespace rispa::daemon
