#include "rispa/daemon/program.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

namespace rispa::daemon {
namespace {

std::vector<double> to_metres(std::span<const double> mm) {
  std::vector<double> m;
  m.reserve(mm.size());
  for (const double value : mm) m.push_back(value * 1e-3);
  return m;
}

model::Preset preset_of(const std::string& name) {
  const auto preset = model::preset_from_name(name);
  if (!preset) throw std::runtime_error("unknown preset '" + name + "'");
  return *preset;
}

}  // namespace

ProgramBuilder::ProgramBuilder(const Configuration& configuration) : configuration_(&configuration) {}

std::unique_ptr<const model::Reference> ProgramBuilder::make_reference(const ProgramSpec& spec,
                                                                       std::span<const double> start_mm) const {
  const std::size_t n = configuration_->hcs_count();
  switch (spec.kind) {
    case ProgramKind::regulation:
      return std::make_unique<model::RegulationReference>(
          to_metres(start_mm), to_metres(spec.target_mm), spec.time_s, 0.0,
          spec.paced ? model::RegulationShape::paced : model::RegulationShape::finite_time);
    case ProgramKind::peristalsis: {
      model::PeristalsisSettings wave;
      wave.frequency_hz = spec.frequency_hz;
      wave.amplitude_m = spec.amplitude_mm * 1e-3;
      wave.offset_m = spec.offset_mm * 1e-3;
      wave.pattern = spec.symmetric ? model::WavePattern::symmetric : model::WavePattern::travelling;
      wave.ramp_s = spec.ramp_s;
      return std::make_unique<model::PeristalsisReference>(n, wave);
    }
    case ProgramKind::preset:
      return model::make_preset(preset_of(spec.preset), n, configuration_->plant ? configuration_->plant->realism.seed : 1);
    case ProgramKind::trajectory:
      return std::make_unique<model::TrajectoryReference>(
          model::TrajectoryReference::load(spec.trajectory_file, n, configuration_->model.hcs.front().stroke_m,
                                           trajectory_limits()));
    case ProgramKind::stream:
      // Hold where the ring is; streamed set-points then move it (transition()).
      return std::make_unique<model::RegulationReference>(to_metres(start_mm), to_metres(start_mm), 0.5);
    case ProgramKind::none:
      break;
  }
  throw std::runtime_error("no program to run (type = \"none\")");
}

model::FileLimits ProgramBuilder::trajectory_limits() const {
  model::FileLimits limits;
  limits.max_bytes = static_cast<std::uint64_t>(configuration_->daemon.program.trajectory_max_mib) << 20;
  return limits;
}

std::shared_ptr<const control::ProgramPlan> ProgramBuilder::make_plan(const model::Reference& reference) const {
  control::PlanResult result = control::ProgramPlan::build(configuration_->model, configuration_->controller, reference);
  if (!result.plan) throw std::runtime_error("cannot build the controller's plan: " + result.error);
  return std::move(result.plan);
}

std::unique_ptr<Program> ProgramBuilder::build(const ProgramSpec& spec, std::span<const double> start_mm) const {
  auto program = std::make_unique<Program>();
  program->spec = spec;
  program->reference = make_reference(spec, start_mm);
  program->plan = make_plan(*program->reference);
  // Regulation ends at its prescribed time, a trajectory with its file; the periodic programs run
  // until stopped unless a duration is given.
  double end_s = std::numeric_limits<double>::infinity();
  if (spec.kind == ProgramKind::regulation || spec.kind == ProgramKind::trajectory) {
    end_s = program->reference->duration_s();
  }
  if (spec.duration_s > 0.0) end_s = spec.duration_s;
  program->end_s = end_s;
  if (std::isfinite(end_s) && program->plan->periodic() && program->holds_at_end()) {
    const std::size_t n = configuration_->hcs_count();
    std::vector<model::ReferenceSample> last(n);
    program->reference->sample(end_s, last);
    std::vector<double> z_m;
    for (const auto& sample : last) z_m.push_back(sample.z_m);
    program->hold_reference = std::make_unique<model::RegulationReference>(z_m, z_m, configuration_->controller.horizon_s);
    program->hold_plan = make_plan(*program->hold_reference);
  }
  return program;
}

void ProgramBuilder::validate(const ProgramSpec& spec) const {
  const std::vector<double> rest(configuration_->hcs_count(), 0.0);
  (void)make_reference(spec, rest);
}

std::unique_ptr<Program> ProgramBuilder::transition(std::span<const double> from_mm, std::span<const double> to_mm,
                                                    double time_s, ProgramKind kind) const {
  auto program = std::make_unique<Program>();
  program->spec.kind = kind;
  program->spec.on_end = ProgramEnd::hold;
  program->spec.target_mm.assign(to_mm.begin(), to_mm.end());
  program->spec.time_s = time_s;
  program->reference = std::make_unique<model::RegulationReference>(to_metres(from_mm), to_metres(to_mm), time_s);
  program->plan = make_plan(*program->reference);
  // Never "ends": it holds its target until the next program or set-point.
  return program;
}

}  // namespace rispa::daemon
