// rispa-design gains: the gains over time of a regulation 0 -> target in T, FH-SDRE and conventional SDRE,
// from the same Riccati table the daemon builds ([model] and [controller] of --config). CSV on --out, one row
// per sample:
//   t, k_r_fh, k_r_sdre (kPa/mm, the position gain of HCS 1 at r = target), u_ff_fh, u_ff_sdre (kPa)
// The position gain is the one that makes the finite-time effect: it grows as the time to go shrinks.
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <vector>

#include "commands.hpp"
#include "rispa/config/includes.hpp"
#include "rispa/config/section_reader.hpp"
#include "rispa/control/controller_config.hpp"
#include "rispa/control/program_plan.hpp"
#include "rispa/model/params_config.hpp"
#include "rispa/model/reference.hpp"

namespace rispa::design {
namespace {

struct GainsOptions {
  std::string config_path;
  double target_mm = 15.0;
  double time_s = 1.0;
  double duration_s = 0.0;
  std::string out_path;
};

int run_gains(const GainsOptions& options) {
  const toml::table root = config::parse_file_with_includes(options.config_path);
  config::SectionReader reader(root, options.config_path, "");
  std::optional<config::SectionReader> model_section = reader.table_if("model");
  const model::RingParameters ring =
      model_section ? model::load_ring_parameters(*model_section) : model::RingParameters::defaults();
  std::optional<config::SectionReader> controller_section = reader.table_if("controller");
  const control::ControllerConfig controller =
      controller_section ? control::load_controller_config(*controller_section) : control::ControllerConfig{};
  const std::size_t n = ring.hcs_count();
  const model::RegulationReference reference(
      std::vector<double>(n, 0.0), std::vector<double>(n, options.target_mm * 1e-3), options.time_s);
  const control::PlanResult built = control::ProgramPlan::build(ring, controller, reference);
  if (!built.plan) {
    std::cerr << "rispa-design gains: " << built.error << "\n";
    return 1;
  }
  std::ofstream out(options.out_path);
  if (!out) {
    std::cerr << "rispa-design gains: cannot write " << options.out_path << "\n";
    return 1;
  }
  const control::ProgramPlan& plan = *built.plan;
  const double dt = plan.sample_period_s();
  const double duration_s = options.duration_s > 0.0 ? options.duration_s : options.time_s + 1.0;
  out << "t,k_r_fh,k_r_sdre,u_ff_fh,u_ff_sdre\n";
  out.precision(9);
  for (std::int64_t k = 0; static_cast<double>(k) * dt <= duration_s + 1e-9; ++k) {
    control::TickGains fh, sdre;
    if (!plan.gains(0, k, options.target_mm, control::ControlMode::fh_sdre, fh) ||
        !plan.gains(0, k, options.target_mm, control::ControlMode::sdre, sdre)) {
      std::cerr << "rispa-design gains: no gains at sample " << k << "\n";
      return 1;
    }
    out << static_cast<double>(k) * dt << ',' << fh.k(0) << ',' << sdre.k(0) << ',' << fh.u_ff_kpa << ','
        << sdre.u_ff_kpa << '\n';
  }
  out.close();
  if (!out) {
    std::cerr << "rispa-design gains: error writing " << options.out_path << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

void register_gains_command(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<GainsOptions>();
  CLI::App* gains =
      app.add_subcommand("gains", "gains over time of a regulation, FH-SDRE and conventional SDRE");
  gains
      ->add_option("--config", options->config_path, "configuration file ([model] and [controller] are used)")
      ->required()
      ->check(CLI::ExistingFile);
  gains->add_option("--target-mm", options->target_mm, "regulation target, mm (default 15)")
      ->check(CLI::Range(0.0, 50.0));
  gains->add_option("--time-s", options->time_s, "prescribed time T, s (default 1)")
      ->check(CLI::Range(0.02, 3600.0));
  gains->add_option("--duration", options->duration_s, "rows up to this time, s (default T + 1)")
      ->check(CLI::Range(0.0, 3600.0));
  gains->add_option("--out", options->out_path, "CSV output")->required();
  gains->callback([options, &exit_code] {
    try {
      exit_code = run_gains(*options);
    } catch (const std::exception& error) {
      std::cerr << "rispa-design gains: " << error.what() << "\n";
      exit_code = 1;
    }
  });
}

}  // namespace rispa::design
