#include "rispa/model/params_config.hpp"

#include <array>
#include <limits>
#include <string>

#include "rispa/config/section_reader.hpp"

namespace rispa::model {
namespace {

using config::SectionReader;

constexpr const auto& kMembers = kHcsParameterMembers;

constexpr double kLowest = std::numeric_limits<double>::lowest();
constexpr double kHighest = std::numeric_limits<double>::max();
constexpr std::size_t kMaxRings = 64;

std::string scale_key(std::string_view key) { return std::string(key) + "_scale"; }

// What one table says about each member: an absolute value, or (plant only) a factor on the model's value.
struct MemberSetting {
  std::optional<double> absolute;
  std::optional<double> scale;
};
using MemberSettings = std::array<MemberSetting, kMembers.size()>;

// The per-HCS keys of PlantRealism in [[plant.hcs]] (load_plant_realism reads them).
constexpr std::array<std::string_view, 3> kHcsRealismKeys{"regulator_time_constant_s", "sensor_gain",
                                                          "sensor_offset_mm"};

// `plant`: a [plant] table, where <member>_scale is allowed and the regulator lag has its own key.
MemberSettings read_settings(SectionReader& reader, bool plant) {
  const bool scales_allowed = plant;
  MemberSettings settings;
  for (std::size_t m = 0; m < kMembers.size(); ++m) {
    const std::string_view key = kMembers[m].key;
    const std::string scale = scale_key(key);
    if (plant && key == kRegulatorLagKey) {
      for (const std::string& given : {std::string(key), scale}) {
        if (reader.has(given)) {
          reader.fail(given,
                      "the simulated regulator's lag is regulator_time_constant_s ([plant] or "
                      "[[plant.hcs]]); regulator_lag_s is the controller's model ([model])");
        }
      }
      continue;
    }
    if (reader.has(key)) settings[m].absolute = reader.number(key, kLowest, kHighest);
    if (scales_allowed && reader.has(scale)) {
      if (settings[m].absolute)
        reader.fail(scale, "give either " + std::string(key) + " or " + scale + ", not both");
      settings[m].scale = reader.number(scale, 0.0, kHighest);
    }
  }
  return settings;
}

void apply(const MemberSettings& settings, HcsParameters& target, const HcsParameters& model) {
  for (std::size_t m = 0; m < kMembers.size(); ++m) {
    const auto field = kMembers[m].field;
    if (settings[m].absolute) target.*field = *settings[m].absolute;
    if (settings[m].scale) target.*field = *settings[m].scale * (model.*field);
  }
}

struct Override {
  SectionReader reader;
  std::size_t hcs_index;  // 0-based
  MemberSettings settings;
};

// [[<section>.hcs]] tables, each with a 1-based `index`, at most one per HCS.
std::vector<Override> read_overrides(SectionReader& section, std::size_t hcs_count, bool scales_allowed) {
  std::vector<Override> overrides;
  for (SectionReader& table : section.table_array("hcs")) {
    const auto index = static_cast<std::size_t>(table.integer("index", 1, static_cast<int64_t>(hcs_count)));
    for (const Override& other : overrides) {
      if (other.hcs_index + 1 == index) {
        table.fail("index", "HCS " + std::to_string(index) + " is already overridden at line " +
                                std::to_string(other.reader.line()));
      }
    }
    MemberSettings settings = read_settings(table, scales_allowed);
    if (scales_allowed) {
      for (std::string_view key : kHcsRealismKeys) (void)table.number_or(key, 0.0, kLowest, kHighest);
    }
    table.reject_unknown_keys();
    overrides.push_back({table, index - 1, settings});
  }
  return overrides;
}

// Names the key that set the offending value: the HCS's own table, else the section, else the default.
[[noreturn]] void fail_validation(const SectionReader& section, const std::vector<Override>& overrides,
                                  const RingParameterError& error) {
  const std::string& field = error.error.field;
  if (!error.hcs_index) section.fail(field, error.error.message);
  const std::string message = "HCS " + std::to_string(*error.hcs_index + 1) + ": " + error.error.message;
  const auto fail_if_set = [&](const SectionReader& reader) {
    if (reader.has(field)) reader.fail(field, message);
    if (reader.has(scale_key(field))) reader.fail(scale_key(field), message);
  };
  for (const Override& o : overrides) {
    if (o.hcs_index == *error.hcs_index) fail_if_set(o.reader);
  }
  fail_if_set(section);
  // A constraint between two members broken by setting the other one: name the one that was set.
  const std::string_view partner = field == "inner_radius_m" ? "outer_radius_m"
                                   : field == "stroke_m"     ? "inner_radius_m"
                                                             : "";
  if (!partner.empty()) {
    const std::string with_default = message + " (" + field + " has its default value)";
    for (const Override& o : overrides) {
      if (o.hcs_index == *error.hcs_index && o.reader.has(partner)) o.reader.fail(partner, with_default);
    }
    if (section.has(partner)) section.fail(partner, with_default);
  }
  section.fail(field, message + " (the default value)");
}

}  // namespace

RingParameters load_ring_parameters(SectionReader& model_section) {
  const auto rings = static_cast<std::size_t>(model_section.integer_or("ring_count", 1, 1, kMaxRings));
  const HcsParameters defaults{};
  HcsParameters common = defaults;
  apply(read_settings(model_section, false), common, defaults);
  RingParameters ring{rings, std::vector<HcsParameters>(rings * kHcsPerRing, common)};
  const std::vector<Override> overrides = read_overrides(model_section, ring.hcs_count(), false);
  for (const Override& o : overrides) apply(o.settings, ring.hcs[o.hcs_index], common);
  model_section.reject_unknown_keys();
  if (auto error = validate(ring)) fail_validation(model_section, overrides, *error);
  return ring;
}

RingParameters load_plant_parameters(SectionReader& plant_section, const RingParameters& model) {
  RingParameters plant = model;
  const MemberSettings common = read_settings(plant_section, true);
  for (std::size_t i = 0; i < plant.hcs_count(); ++i) apply(common, plant.hcs[i], model.hcs[i]);
  const std::vector<Override> overrides = read_overrides(plant_section, plant.hcs_count(), true);
  for (const Override& o : overrides) apply(o.settings, plant.hcs[o.hcs_index], model.hcs[o.hcs_index]);
  if (auto error = validate(plant)) fail_validation(plant_section, overrides, *error);
  return plant;
}

PlantRealism load_plant_realism(SectionReader& plant_section, std::size_t hcs_count) {
  PlantRealism r;
  r.regulator_time_constant_s =
      plant_section.number_or("regulator_time_constant_s", r.regulator_time_constant_s, 0.0, 10.0);
  r.dac_full_scale_pa = plant_section.number_or("dac_full_scale_pa", r.dac_full_scale_pa, 0.0, 1e7);
  r.dac_bits = static_cast<int>(plant_section.integer_or("dac_bits", r.dac_bits, 1, 24));
  r.sensor_noise_counts = plant_section.number_or("sensor_noise_counts", r.sensor_noise_counts, 0.0, 65535.0);
  r.seed = static_cast<std::uint64_t>(
      plant_section.integer_or("seed", static_cast<int64_t>(r.seed), 0, std::numeric_limits<int64_t>::max()));
  r.integration_step_s = plant_section.number_or("integration_step_s", r.integration_step_s, 0.0, 0.01);
  for (SectionReader& table : plant_section.table_array("hcs")) {
    if (r.hcs.empty()) r.hcs.assign(hcs_count, HcsRealism{r.regulator_time_constant_s, 1.0, 0.0});
    const auto index = static_cast<std::size_t>(table.integer("index", 1, static_cast<int64_t>(hcs_count)));
    HcsRealism& h = r.hcs[index - 1];
    h.regulator_time_constant_s = table.number_or(kHcsRealismKeys[0], h.regulator_time_constant_s, 0.0, 10.0);
    h.sensor_gain = table.number_or(kHcsRealismKeys[1], h.sensor_gain, 0.5, 2.0);
    h.sensor_offset_m = table.number_or(kHcsRealismKeys[2], h.sensor_offset_m * 1e3, -10.0, 10.0) * 1e-3;
    if (auto error = validate_per_hcs(r); error && error->hcs_index == index - 1) {
      table.fail(error->error.field, error->error.message);
    }
  }
  std::optional<SectionReader> sensor = plant_section.table_if("sensor");
  if (sensor) {
    SensorCurveParameters& s = r.sensor;
    s.scale_counts_m2 = sensor->number_or("scale_counts_m2", s.scale_counts_m2, 0.0, kHighest);
    s.offset_m = sensor->number_or("offset_m", s.offset_m, 0.0, 1.0);
    s.baseline_counts = sensor->number_or("baseline_counts", s.baseline_counts, 0.0, 65535.0);
    s.rest_distance_m = sensor->number_or("rest_distance_m", s.rest_distance_m, 0.0, 1.0);
    sensor->reject_unknown_keys();
  }
  if (auto error = validate_per_hcs(r); error && error->hcs_index) {
    plant_section.fail("hcs", "HCS " + std::to_string(*error->hcs_index + 1) + ": " + error->error.field +
                                  ": " + error->error.message);
  }
  if (auto error = validate(r)) {
    constexpr std::string_view kSensorPrefix = "sensor.";
    if (error->field.starts_with(kSensorPrefix)) {
      const std::string key = error->field.substr(kSensorPrefix.size());
      if (sensor) sensor->fail(key, error->message);
    }
    plant_section.fail(error->field, error->message);
  }
  return r;
}

PlantConfiguration load_plant(SectionReader& plant_section, const RingParameters& model) {
  PlantConfiguration configuration{load_plant_parameters(plant_section, model),
                                   load_plant_realism(plant_section, model.hcs_count())};
  // The plant's parameters hold the truth: its regulators' lags too (the simulation reads the realism's).
  for (std::size_t i = 0; i < configuration.parameters.hcs_count(); ++i) {
    configuration.parameters.hcs[i].regulator_lag_s = configuration.realism.of(i).regulator_time_constant_s;
  }
  plant_section.reject_unknown_keys();
  return configuration;
}

}  // namespace rispa::model
