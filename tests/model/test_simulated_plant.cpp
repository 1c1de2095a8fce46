#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "rispa/config/section_reader.hpp"
#include "rispa/model/params_config.hpp"
#include "rispa/model/simulated_plant.hpp"

using namespace rispa::model;

namespace {

constexpr double kTickS = 0.02;

PlantRealism ideal_realism() {
  PlantRealism realism;
  realism.regulator_time_constant_s = 0.0;
  realism.dac_bits = 24;
  realism.sensor_noise_counts = 0.0;
  return realism;
}

void hold(SimulatedPlant& plant, double pressure_pa) {
  const std::vector<double> setpoints(plant.hcs_count(), pressure_pa);
  plant.set_pressure_setpoints_pa(setpoints);
}

// An independent reference: classical RK4 with a tiny step on x' = f(x) + g(x) p and the regulator lag.
struct FineRk4 {
  HcsDynamics dynamics;
  double time_constant_s;
  HcsState x = HcsState::Zero();
  double pressure_pa = 0.0;

  void advance(double dt_s, double setpoint_pa, double h_s) {
    const auto steps = static_cast<long>(std::llround(dt_s / h_s));
    using V = Eigen::Matrix<double, 5, 1>;
    const auto rate = [&](const V& v) {
      V d;
      d.head<4>() = dynamics.derivative(v.head<4>(), v(4));
      d(4) = time_constant_s > 0.0 ? (setpoint_pa - v(4)) / time_constant_s : 0.0;
      return d;
    };
    V v;
    v << x, time_constant_s > 0.0 ? pressure_pa : setpoint_pa;
    for (long k = 0; k < steps; ++k) {
      const V k1 = rate(v);
      const V k2 = rate(v + 0.5 * h_s * k1);
      const V k3 = rate(v + 0.5 * h_s * k2);
      const V k4 = rate(v + h_s * k3);
      v += h_s / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    x = v.head<4>();
    pressure_pa = v(4);
  }
};

TEST_CASE("Undamped and unforced, the plant conserves T + V over 10 s") {
  RingParameters ring = RingParameters::defaults();
  for (HcsParameters& hcs : ring.hcs) {
    hcs.damping_n_s_per_m = 0.0;
    hcs.torsional_damping_n_m_s_per_rad = 0.0;
  }
  SimulatedPlant plant(ring, PlantRealism{});  // the default integration step
  for (std::size_t i = 0; i < plant.hcs_count(); ++i) {
    HcsState x;
    const double k = static_cast<double>(i);
    x << 0.004 + 0.003 * k, 0.05 - 0.02 * k, 0.15 - 0.05 * k, 3.0 - k;
    plant.set_state(i, x);
  }
  const double initial = plant.energy_j();
  REQUIRE(initial > 0.0);
  double worst = 0.0;
  for (int tick = 0; tick < 500; ++tick) {
    plant.advance(kTickS);
    worst = std::max(worst, std::abs(plant.energy_j() - initial) / initial);
  }
  CHECK(plant.time_s() == Approx(10.0));
  INFO("largest relative energy error " << worst);
  CHECK(worst < 1e-6);
  // It really oscillated and exchanged energy between the modes.
  CHECK(std::abs(plant.state(0)(kAngleRate)) > 0.01);
}

// The largest error of the plant against a fine RK4 of the nonlinear model, with the regulator lag and a
// set-point moving every tick, relative to each state's range over the run.
double error_against_fine_rk4(double integration_step_s) {
  const RingParameters ring = RingParameters::defaults();
  PlantRealism realism = ideal_realism();
  realism.regulator_time_constant_s = 0.05;
  realism.integration_step_s = integration_step_s;
  SimulatedPlant plant(ring, realism);
  HcsState x0;
  x0 << 0.005, 0.02, 0.2, 8.0;
  plant.set_state(0, x0);
  FineRk4 reference{HcsDynamics{ring.hcs[0]}, realism.regulator_time_constant_s, x0, 0.0};
  HcsState range = HcsState::Zero();
  HcsState error = HcsState::Zero();
  for (int tick = 0; tick < 150; ++tick) {
    const double t = tick * kTickS;
    hold(plant, 25e3 + 20e3 * std::sin(2.0 * t));
    plant.advance(kTickS);
    reference.advance(kTickS, plant.dac_pressure_pa(0), 2e-6);
    range = range.cwiseMax(reference.x.cwiseAbs());
    error = error.cwiseMax((plant.state(0) - reference.x).cwiseAbs());
    CHECK(plant.regulator_pressure_pa(0) == Approx(reference.pressure_pa).epsilon(1e-10));
  }
  return error.cwiseQuotient(range).maxCoeff();
}

}  // namespace

TEST_CASE("The plant matches a fine RK4 of the nonlinear model and converges as the step shrinks") {
  const double at_default = error_against_fine_rk4(PlantRealism{}.integration_step_s);
  const double at_quarter = error_against_fine_rk4(PlantRealism{}.integration_step_s / 4);
  INFO("relative error " << at_default << " at the default step, " << at_quarter << " at a quarter of it");
  // Measured: 2.2e-5 and 4.5e-7 (the first tick's transient, where the nonlinear remainder meets the
  // stiff -6000 s^-1 mode; the Lawson scheme is 4th order only once that mode has decayed).
  CHECK(at_default < 1e-4);
  CHECK(at_quarter < at_default / 16);
}

TEST_CASE("The stiff plant is stable for any advance and reaches A_b p / k") {
  const RingParameters ring = RingParameters::defaults();
  SimulatedPlant coarse(ring, ideal_realism());
  SimulatedPlant fine(ring, ideal_realism());
  hold(coarse, 40e3);
  hold(fine, 40e3);
  coarse.advance(6.0);
  for (int tick = 0; tick < 300; ++tick) fine.advance(kTickS);
  const HcsParameters& p = ring.hcs[0];
  const double r_ss = p.bellows_area_m2 * 40e3 / p.stiffness_n_per_m;
  for (std::size_t i = 0; i < ring.hcs_count(); ++i) {
    CHECK(std::isfinite(coarse.state(i).norm()));
    CHECK(coarse.state(i)(kRadial) == Approx(fine.state(i)(kRadial)).epsilon(1e-10));
    CHECK(fine.state(i)(kRadial) == Approx(r_ss).epsilon(1e-4));
  }
}

TEST_CASE("Set-points are clamped, DAC-quantised and lagged by the regulator") {
  PlantRealism realism;
  realism.dac_full_scale_pa = 100e3;
  realism.dac_bits = 8;
  SimulatedPlant plant(RingParameters::defaults(), realism);
  const double step = 100e3 / 255.0;
  const std::vector<double> setpoints{40e3, -10.0, 2e5, std::nan(""), 1000.0};
  plant.set_pressure_setpoints_pa(setpoints);
  CHECK(plant.dac_pressure_pa(0) == Approx(std::round(40e3 / step) * step));
  CHECK(std::abs(plant.dac_pressure_pa(0) - 40e3) <= step / 2);
  CHECK(plant.dac_pressure_pa(1) == 0.0);
  CHECK(plant.dac_pressure_pa(2) == Approx(100e3));
  CHECK(plant.dac_pressure_pa(3) == 0.0);
  CHECK(plant.dac_pressure_pa(4) == Approx(step * 3));
  CHECK(plant.regulator_pressure_pa(0) == 0.0);
  plant.advance(0.05);  // one time constant
  CHECK(plant.regulator_pressure_pa(0) ==
        Approx(plant.dac_pressure_pa(0) * (1.0 - std::exp(-1.0))).epsilon(1e-12));
  plant.advance(1.0);
  CHECK(plant.regulator_pressure_pa(0) == Approx(plant.dac_pressure_pa(0)).epsilon(1e-8));
}

TEST_CASE("Sensor counts: the curve plus seeded noise, quantised and saturated") {
  PlantRealism realism;
  realism.sensor_noise_counts = 8.0;
  realism.seed = 1234;
  SimulatedPlant plant(RingParameters::defaults(), realism);
  HcsState x = HcsState::Zero();
  x(kRadial) = 0.010;
  plant.set_state(0, x);
  const double ideal = plant.sensor_curve().counts(0.010);
  double sum = 0.0;
  double sum_squares = 0.0;
  constexpr int kReads = 20000;
  for (int k = 0; k < kReads; ++k) {
    const double deviation = plant.sensor_counts(0) - ideal;
    sum += deviation;
    sum_squares += deviation * deviation;
  }
  CHECK(std::abs(sum / kReads) < 0.3);
  CHECK(std::sqrt(sum_squares / kReads) == Approx(std::sqrt(8.0 * 8.0 + 1.0 / 12.0)).epsilon(0.03));
  x(kRadial) = -0.003;  // pressed against the sensor
  plant.set_state(1, x);
  CHECK(plant.sensor_counts(1) == 65535);
}

TEST_CASE("The same seed gives the same run; another seed other noise; streams are per sensor") {
  const auto run = [](std::uint64_t seed, bool read_others) {
    PlantRealism realism;
    realism.seed = seed;
    SimulatedPlant plant(RingParameters::defaults(), realism);
    std::vector<std::uint16_t> counts;
    for (int tick = 0; tick < 100; ++tick) {
      hold(plant, 20e3 + 100.0 * tick);
      plant.advance(kTickS);
      counts.push_back(plant.sensor_counts(2));
      if (read_others) (void)plant.sensor_counts(3);
    }
    counts.push_back(static_cast<std::uint16_t>(plant.state(2)(kRadial) * 1e6));
    return counts;
  };
  CHECK(run(5, false) == run(5, false));
  CHECK(run(5, false) == run(5, true));
  CHECK(run(5, false) != run(6, false));

  PlantRealism realism;
  SimulatedPlant plant(RingParameters::defaults(), realism);
  std::vector<std::uint16_t> first;
  for (int k = 0; k < 10; ++k) first.push_back(plant.sensor_counts(0));
  hold(plant, 30e3);
  plant.advance(1.0);
  plant.reset();
  CHECK(plant.time_s() == 0.0);
  CHECK(plant.state(0).isZero());
  CHECK(plant.dac_pressure_pa(0) == 0.0);
  std::vector<std::uint16_t> again;
  for (int k = 0; k < 10; ++k) again.push_back(plant.sensor_counts(0));
  CHECK(first == again);
}

TEST_CASE("A [plant] section makes the plant differ from the controller's model") {
  const toml::table root = rispa::config::parse_string(
      "[model]\nring_count = 2\n[plant]\nstiffness_n_per_m_scale = 1.1\n[[plant.hcs]]\nindex = 7\n"
      "bellows_area_m2_scale = 0.9\n",
      "mismatch.toml");
  rispa::config::SectionReader reader(root, "mismatch.toml", "");
  rispa::config::SectionReader model_section = reader.table("model");
  const RingParameters model = load_ring_parameters(model_section);
  rispa::config::SectionReader plant_section = reader.table("plant");
  const PlantConfiguration configuration = load_plant(plant_section, model);
  PlantRealism realism = configuration.realism;
  realism.dac_bits = 24;
  SimulatedPlant plant(configuration.parameters, realism);
  SimulatedPlant nominal(model, realism);
  REQUIRE(plant.hcs_count() == 10);
  hold(plant, 50e3);
  hold(nominal, 50e3);
  plant.advance(10.0);
  nominal.advance(10.0);
  CHECK(nominal.state(0)(kRadial) == Approx(0.020).epsilon(1e-6));
  CHECK(plant.state(0)(kRadial) == Approx(0.020 / 1.1).epsilon(1e-6));
  CHECK(plant.state(6)(kRadial) == Approx(0.020 * 0.9 / 1.1).epsilon(1e-6));
}

TEST_CASE("The plant rejects an empty ring and an invalid realism") {
  CHECK_THROWS_AS(SimulatedPlant(RingParameters{1, {}}, PlantRealism{}), std::invalid_argument);
  PlantRealism realism;
  realism.integration_step_s = 0.0;
  CHECK_THROWS_AS(SimulatedPlant(RingParameters::defaults(), realism), std::invalid_argument);
}

TEST_CASE("A regulator lag of the smallest accepted time constant keeps the plant finite") {
  PlantRealism realism = ideal_realism();
  realism.regulator_time_constant_s = 1e-320;  // 1/τ = inf: rejected rather than a NaN plant
  CHECK_THROWS_AS(SimulatedPlant(RingParameters::defaults(), realism), std::invalid_argument);
  realism.regulator_time_constant_s = 1e-6;
  SimulatedPlant plant(RingParameters::defaults(), realism);
  hold(plant, 50e3);
  for (int k = 0; k < 250; ++k) plant.advance(kTickS);
  CHECK(plant.regulator_pressure_pa(0) == Approx(50e3));
  CHECK(plant.state(0)(kRadial) == Approx(0.020).epsilon(1e-3));
}
