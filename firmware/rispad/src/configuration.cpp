#include "rispa/daemon/configuration.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "rispa/config/includes.hpp"
#include "rispa/config/overrides.hpp"
#include "rispa/config/section_reader.hpp"
#include "rispa/daemon/daemon_sections_loader.hpp"
#include "rispa/daemon/program.hpp"

namespace rispa::daemon {
namespace {

using config::ConfigError;
using config::SectionReader;

using config::format_number;

// The stroke guard against the model's stroke: no nearer than the stroke (a program may go there), no further
// than kStrokeGuardMarginFraction of it past either end.
void check_stroke_guard(SectionReader& root, const Configuration& configuration) {
  const auto& hcs = configuration.model.hcs;
  const auto [shortest, longest] = std::minmax_element(
      hcs.begin(), hcs.end(), [](const auto& a, const auto& b) { return a.stroke_m < b.stroke_m; });
  const double margin_mm = kStrokeGuardMarginFraction * shortest->stroke_m * 1e3;
  const LimitsConfig& limits = configuration.daemon.limits;
  auto section = root.table("limits");
  if (limits.stroke_min_mm < -margin_mm) {
    section.fail("stroke_min_mm", "must be at least " + format_number(-margin_mm) +
                                      " mm (a quarter of the model's " +
                                      format_number(shortest->stroke_m * 1e3) +
                                      " mm stroke below 0): wider, the guard "
                                      "misses a sensor reading the ring far out of its stroke");
  }
  const double upper_mm = shortest->stroke_m * 1e3 + margin_mm;
  if (limits.stroke_max_mm > upper_mm) {
    section.fail("stroke_max_mm", "must be at most " + format_number(upper_mm) + " mm (the model's " +
                                      format_number(shortest->stroke_m * 1e3) +
                                      " mm stroke plus a quarter): wider, a run-away HCS is not caught");
  }
  if (limits.stroke_max_mm < longest->stroke_m * 1e3) {
    section.fail("stroke_max_mm", "must be at least the model's stroke (" +
                                      format_number(longest->stroke_m * 1e3) +
                                      " mm): a program may go there, and the guard would trip on it");
  }
}

// What a program must satisfy before it is built, named by its [program] key: the stroke rule, a periodic
// plan's size (a trajectory's file is read by --check-config, not here).
void check_programs(SectionReader& root, const Configuration& configuration) {
  const ProgramBuilder builder(configuration);
  const ProgramSpec& spec = configuration.daemon.program.spec;
  if (auto program = root.table_if("program")) {
    if (auto problem = stroke_problem(spec, configuration.model))
      program->fail(problem->key, problem->message);
    if (spec.kind != ProgramKind::none && spec.kind != ProgramKind::trajectory) {
      if (auto problem = builder.plan_size_problem(spec)) program->fail(problem->key, problem->message);
    }
  }
}

// A noise-free simulated sensor at rest reads the same counts every period: the stuck-sensor check trips.
void check_plant(SectionReader& root, const Configuration& configuration) {
  if (!configuration.plant || configuration.plant->realism.sensor_noise_counts >= 1.0) return;
  root.table("plant").fail("sensor_noise_counts",
                           "must be at least 1 count: a noise-free simulated sensor at rest "
                           "reads the same counts every period and trips the stuck-sensor check");
}

// After a set-point falls from p_max, the regulator's pressure takes lag * ln(p_max / margin) to come within
// the stuck-open margin of it: the stuck-open window must outlast that, or healthy valves read stuck open.
void check_regulator_lag(SectionReader& root, const Configuration& configuration, std::string_view section,
                         std::string_view key, std::span<const double> lags_s) {
  const double lag_s = *std::max_element(lags_s.begin(), lags_s.end());
  const DaemonSections& daemon = configuration.daemon;
  const double p_max_kpa = *std::max_element(daemon.limits.p_max_kpa.begin(), daemon.limits.p_max_kpa.end());
  const double settle_s = lag_s * std::log(p_max_kpa / daemon.valve_node.stuck_open_margin_kpa);
  const double window_s =
      daemon.valve_node.stuck_open_window_periods * static_cast<double>(daemon.loop.period_ns) * 1e-9;
  if (settle_s > window_s) {
    root.table(section).fail(key, "a pressure falling from p_max takes " + format_number(settle_s) +
                                      " s to come within the stuck-open margin, longer than [valve_node] "
                                      "stuck_open_window_periods (" +
                                      format_number(window_s) + " s): healthy valves would read stuck open");
  }
}

Configuration read_root(const toml::table& root_table, const std::string& file) {
  SectionReader root(root_table, file, "");
  Configuration configuration;
  configuration.path = file;
  {
    auto model = root.table("model");
    configuration.model = model::load_ring_parameters(model);
    if (configuration.model.hcs_count() > kMaxHcs) {
      model.fail("ring_count", "at most " + std::to_string(kMaxHcs) + " HCS are supported");
    }
  }
  configuration.daemon = read_daemon_sections(root, configuration.model.hcs_count());

  const bool simulated = configuration.daemon.backend == Backend::simulation;
  if (simulated) {
    auto plant = root.table("plant");
    configuration.plant = model::load_plant(plant, configuration.model);
  } else if (root.has("plant")) {
    root.fail("plant", "a simulated plant only exists with [hardware] backend = \"sim\"");
  }
  {
    auto controller = root.table("controller");
    configuration.controller = control::load_controller_config(controller);
    const double loop_period_s = static_cast<double>(configuration.daemon.loop.period_ns) * 1e-9;
    if (std::abs(configuration.controller.sample_period_s - loop_period_s) > 1e-9) {
      controller.fail("sample_period_s", "must equal the loop period ([loop] period_ms)");
    }
    if (auto problem = control::validate(configuration.controller)) {
      // validate() answers "key: what is wrong"; point at that key.
      const auto colon = problem->find(':');
      const std::string key = colon == std::string::npos ? "mode" : problem->substr(0, colon);
      controller.fail(key, colon == std::string::npos ? *problem : problem->substr(colon + 2));
    }
  }
  check_stroke_guard(root, configuration);
  check_plant(root, configuration);
  std::vector<double> lags_s;
  for (const auto& hcs : configuration.model.hcs) lags_s.push_back(hcs.regulator_lag_s);
  check_regulator_lag(root, configuration, "model", "regulator_lag_s", lags_s);
  if (configuration.plant) {
    lags_s.clear();
    for (const auto& hcs : configuration.plant->parameters.hcs) lags_s.push_back(hcs.regulator_lag_s);
    check_regulator_lag(root, configuration, "plant", "regulator_time_constant_s", lags_s);
  }
  check_programs(root, configuration);
  root.reject_unknown_keys();
  configuration.model_in_use = std::make_shared<ModelInUse>(configuration.model, file);
  return configuration;
}

}  // namespace

Configuration load_configuration(const std::string& path, std::span<const std::string> overrides) {
  toml::table root = config::parse_file_with_includes(path);
  const std::vector<config::Override> parsed = config::parse_overrides(overrides);
  config::apply_overrides(root, parsed);
  try {
    return read_root(root, path);
  } catch (const ConfigError& error) {
    config::rethrow_for_overrides(error, parsed);
  }
}

Configuration load_configuration_text(std::string_view text, const std::string& source_name) {
  return read_root(config::parse_string(text, source_name), source_name);
}

}  // namespace rispa::daemon
