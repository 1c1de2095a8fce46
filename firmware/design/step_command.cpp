// rispa-design step: the open-loop step response of every HCS on the simulated plant (the paper's Fig. 3).
// The [model] and [plant] sections of --config are used when present (other sections are ignored);
// without --config, the defaults.

#include <cmath>
#include <fstream>
#include <iostream>
#include <optional>
#include <vector>

#include "commands.hpp"
#include "rispa/config/includes.hpp"
#include "rispa/config/section_reader.hpp"
#include "rispa/model/params_config.hpp"
#include "rispa/model/simulated_plant.hpp"

namespace rispa::design {
namespace {

struct StepOptions {
  std::string config_path;
  double pressure_kpa = 0.0;
  double duration_s = 0.0;
  double sample_period_s = 0.01;
  std::string out_path;
};

model::PlantConfiguration plant_configuration(const std::string& config_path) {
  if (config_path.empty()) return {model::RingParameters::defaults(), model::PlantRealism{}};
  const toml::table root = config::parse_file_with_includes(config_path);
  config::SectionReader reader(root, config_path, "");
  std::optional<config::SectionReader> model_section = reader.table_if("model");
  const model::RingParameters model =
      model_section ? model::load_ring_parameters(*model_section) : model::RingParameters::defaults();
  std::optional<config::SectionReader> plant_section = reader.table_if("plant");
  if (!plant_section) return {model, model::PlantRealism{}};
  return model::load_plant(*plant_section, model);
}

int run_step(const StepOptions& options) {
  const model::PlantConfiguration configuration = plant_configuration(options.config_path);
  model::SimulatedPlant plant(configuration.parameters, configuration.realism);
  const double pressure_pa = options.pressure_kpa * 1e3;
  if (pressure_pa > configuration.realism.dac_full_scale_pa) {
    std::cerr << "rispa-design step: " << options.pressure_kpa << " kPa exceeds the DAC full scale of "
              << configuration.realism.dac_full_scale_pa * 1e-3 << " kPa\n";
    return 1;
  }
  std::ofstream out(options.out_path);
  if (!out) {
    std::cerr << "rispa-design step: cannot write " << options.out_path << "\n";
    return 1;
  }
  const std::size_t hcs_count = plant.hcs_count();
  const std::vector<double> setpoints(hcs_count, pressure_pa);
  plant.set_pressure_setpoints_pa(setpoints);
  out << "t";
  for (std::size_t i = 0; i < hcs_count; ++i) out << ",r" << i + 1;
  out << "\n";
  const auto samples = static_cast<long>(std::llround(options.duration_s / options.sample_period_s));
  out.precision(9);
  for (long k = 0; k <= samples; ++k) {
    if (k > 0) plant.advance(options.sample_period_s);
    out << static_cast<double>(k) * options.sample_period_s;
    for (std::size_t i = 0; i < hcs_count; ++i) out << ',' << plant.state(i)(model::kRadial) * 1e3;
    out << "\n";
  }
  out.close();
  if (!out) {
    std::cerr << "rispa-design step: error writing " << options.out_path << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

void register_step_command(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<StepOptions>();
  CLI::App* step = app.add_subcommand("step", "open-loop step response of every HCS on the simulated plant");
  step->add_option("--config", options->config_path, "configuration file ([model] and [plant] are used)")
      ->check(CLI::ExistingFile);
  step->add_option("--pressure-kpa", options->pressure_kpa, "pressure step, kPa")
      ->required()
      ->check(CLI::Range(0.0, 1e4));
  step->add_option("--duration", options->duration_s, "simulated time, s")
      ->required()
      ->check(CLI::Range(1e-3, 1e5));
  step->add_option("--sample-period", options->sample_period_s, "CSV row interval, s (default 0.01)")
      ->check(CLI::Range(1e-5, 1.0));
  step->add_option("--out", options->out_path, "CSV output: t,r1,...,rN (s, mm)")->required();
  step->callback([options, &exit_code] {
    try {
      exit_code = run_step(*options);
    } catch (const std::exception& error) {
      std::cerr << "rispa-design step: " << error.what() << "\n";
      exit_code = 1;
    }
  });
}

}  // namespace rispa::design
