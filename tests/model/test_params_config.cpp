#include <catch2/catch.hpp>
#include <string>

#include "rispa/config/section_reader.hpp"
#include "rispa/model/params_config.hpp"

using rispa::config::ConfigError;
using rispa::config::SectionReader;
using namespace rispa::model;

namespace {

constexpr const char* kFile = "test.toml";

RingParameters model_from(const std::string& text) {
  const toml::table root = rispa::config::parse_string(text, kFile);
  SectionReader root_reader(root, kFile, "");
  SectionReader model = root_reader.table("model");
  return load_ring_parameters(model);
}

PlantConfiguration plant_from(const std::string& text) {
  const toml::table root = rispa::config::parse_string(text, kFile);
  SectionReader root_reader(root, kFile, "");
  SectionReader model_section = root_reader.table("model");
  const RingParameters model = load_ring_parameters(model_section);
  SectionReader plant = root_reader.table("plant");
  return load_plant(plant, model);
}

// The ConfigError of `load`, checked to name the key and line.
template <typename Load>
void check_error(Load load, const std::string& text, const std::string& key, int64_t line,
                 const std::string& fragment = "") {
  try {
    (void)load(text);
    FAIL("no ConfigError for:\n" << text);
  } catch (const ConfigError& error) {
    INFO(error.what());
    CHECK(error.file() == kFile);
    CHECK(error.key() == key);
    CHECK(error.line() == line);
    CHECK(std::string(error.what()).find(fragment) != std::string::npos);
  }
}

}  // namespace

TEST_CASE("[model]: defaults, ring count, common values and per-HCS overrides") {
  CHECK(model_from("[model]\n") == RingParameters::defaults());
  // The overrides as an array of inline tables: the same TOML as [[model.hcs]] sections (the [plant] test).
  const RingParameters ring = model_from(R"(
[model]
ring_count = 2
stiffness_n_per_m = 320
lever_arm_m = 0.0
hcs = [{ index = 7, mass_kg = 0.03 }, { index = 1, damping_n_s_per_m = 140.0 }]
)");
  REQUIRE(ring.hcs_count() == 10);
  CHECK(ring.ring_count == 2);
  for (const HcsParameters& hcs : ring.hcs) {
    CHECK(hcs.stiffness_n_per_m == 320.0);
    CHECK(hcs.lever_arm_m == 0.0);
  }
  CHECK(ring.hcs[6].mass_kg == 0.03);
  CHECK(ring.hcs[5].mass_kg == HcsParameters{}.mass_kg);
  CHECK(ring.hcs[0].damping_n_s_per_m == 140.0);
  CHECK(ring.hcs[1].damping_n_s_per_m == 150.0);
}

TEST_CASE("[model]: validation errors name the file, line and key") {
  SECTION("a value out of its range") {
    check_error(model_from, "[model]\nmass_kg = 0.0\n", "model.mass_kg", 2,
                "HCS 1: must be a finite value > 0");
    check_error(model_from, "[model]\ndamping_n_s_per_m = -1\n", "model.damping_n_s_per_m", 2);
    check_error(model_from, "[model]\n\nbellows_area_m2 = 0\n", "model.bellows_area_m2", 3);
    check_error(model_from, "[model]\nring_count = 0\n", "model.ring_count", 2);
  }
  SECTION("a geometry no HCS can have") {
    check_error(model_from, "[model]\ninner_radius_m = 0.05\n", "model.inner_radius_m", 2, "a0 < b");
    check_error(model_from, "[model]\nstroke_m = 0.03\n", "model.stroke_m", 2, "inner_radius_m");
    // A combination that breaks a default: the default's key is named.
    check_error(model_from, "[model]\nouter_radius_m = 0.02\n", "model.outer_radius_m", 2);
  }
  SECTION("an unknown key, in [model] and in an HCS's table") {
    check_error(model_from, "[model]\nmass = 0.025\n", "model.mass", 2, "unknown key");
    check_error(model_from, "[model]\n[[model.hcs]]\nindex = 2\nmass_kg_scale = 2\n",
                "model.hcs[1].mass_kg_scale", 4, "unknown key");
  }
  SECTION("an HCS's table that is wrong") {
    check_error(model_from, "[model]\n[[model.hcs]]\nindex = 3\nstiffness_n_per_m = 0\n",
                "model.hcs[1].stiffness_n_per_m", 4, "HCS 3");
    check_error(model_from, "[model]\n[[model.hcs]]\nindex = 6\n", "model.hcs[1].index", 3, "out of range");
    check_error(model_from, "[model]\n[[model.hcs]]\nindex = 2\n[[model.hcs]]\nindex = 2\n",
                "model.hcs[2].index", 5, "already overridden");
  }
}

TEST_CASE("[plant]: defaults to the model; scale factors and absolute values override it") {
  const PlantConfiguration same = plant_from("[model]\nring_count = 2\n[plant]\n");
  CHECK(same.parameters == RingParameters::defaults(2));
  CHECK(same.realism == PlantRealism{});

  const PlantConfiguration plant = plant_from(R"(
[model]
stiffness_n_per_m = 280
[[model.hcs]]
index = 2
mass_kg = 0.02
[plant]
stiffness_n_per_m_scale = 1.1
mass_kg_scale = 0.9
damping_n_s_per_m = 160
[[plant.hcs]]
index = 4
stiffness_n_per_m = 250
[[plant.hcs]]
index = 5
mass_kg_scale = 1.2
)");
  const RingParameters& p = plant.parameters;
  REQUIRE(p.hcs_count() == 5);
  CHECK(p.hcs[0].stiffness_n_per_m == Approx(308.0));
  CHECK(p.hcs[0].mass_kg == Approx(0.0225));
  CHECK(p.hcs[1].mass_kg == Approx(0.018));  // relative to that HCS's own model value
  CHECK(p.hcs[2].damping_n_s_per_m == 160.0);
  CHECK(p.hcs[3].stiffness_n_per_m == 250.0);
  CHECK(p.hcs[4].mass_kg == Approx(0.03));  // per-HCS scale replaces the section's
  CHECK(p.hcs[4].stiffness_n_per_m == Approx(308.0));
  CHECK(p.hcs[0].bellows_area_m2 == HcsParameters{}.bellows_area_m2);
}

TEST_CASE("[plant]: realism keys and the sensor table") {
  const PlantConfiguration plant = plant_from(R"(
[model]
[plant]
regulator_time_constant_s = 0.08
dac_full_scale_pa = 200000
dac_bits = 12
sensor_noise_counts = 2.5
seed = 99
integration_step_s = 0.0005
[plant.sensor]
scale_counts_m2 = 2.0
offset_m = 0.001
baseline_counts = 250
rest_distance_m = 0.005
)");
  const PlantRealism& r = plant.realism;
  CHECK(r.regulator_time_constant_s == 0.08);
  CHECK(r.dac_full_scale_pa == 200000.0);
  CHECK(r.dac_bits == 12);
  CHECK(r.sensor_noise_counts == 2.5);
  CHECK(r.seed == 99u);
  CHECK(r.integration_step_s == 0.0005);
  CHECK(r.sensor == SensorCurveParameters{2.0, 0.001, 250.0, 0.005});
}

TEST_CASE("[plant]: errors name the file, line and key") {
  check_error(plant_from, "[model]\n[plant]\nstiffness_n_per_m = 300\nstiffness_n_per_m_scale = 1.1\n",
              "plant.stiffness_n_per_m_scale", 4, "not both");
  check_error(plant_from, "[model]\n[plant]\nmass_kg_scale = 0\n", "plant.mass_kg_scale", 3, "HCS 1");
  check_error(plant_from, "[model]\n[plant]\n[[plant.hcs]]\nindex = 2\ndamping_n_s_per_m_scale = -1\n",
              "plant.hcs[1].damping_n_s_per_m_scale", 5, "out of range");
  check_error(plant_from, "[model]\n[plant]\nring_count = 2\n", "plant.ring_count", 3, "unknown key");
  check_error(plant_from, "[model]\n[plant]\ndac_bits = 32\n", "plant.dac_bits", 3, "out of range");
  check_error(plant_from, "[model]\n[plant]\nintegration_step_s = 0\n", "plant.integration_step_s", 3, "> 0");
  check_error(plant_from, "[model]\n[plant]\n[plant.sensor]\nrest_distance_m = 0\n",
              "plant.sensor.rest_distance_m", 4);
  check_error(plant_from, "[model]\n[plant]\n[plant.sensor]\ngain = 2\n", "plant.sensor.gain", 4,
              "unknown key");
}
