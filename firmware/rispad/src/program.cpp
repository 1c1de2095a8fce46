#include "rispa/daemon/program.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "rispa/model/stroke.hpp"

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

std::vector<double> stroke_m(const model::RingParameters& model) {
  std::vector<double> strokes;
  for (const model::HcsParameters& hcs : model.hcs) strokes.push_back(hcs.stroke_m);
  return strokes;
}

// The [program] key that sets how long the plan of a program is.
const char* plan_length_key(ProgramKind kind) {
  switch (kind) {
    case ProgramKind::regulation:
      return "time_s";
    case ProgramKind::peristalsis:
      return "frequency_hz";
    case ProgramKind::preset:
      return "name";
    case ProgramKind::trajectory:
      return "file";
    case ProgramKind::identify:
      return "hcs";
    case ProgramKind::stream:
    case ProgramKind::rest:
    case ProgramKind::hold:
    case ProgramKind::none:
      break;
  }
  return "type";
}

[[noreturn]] void throw_problem(const ProgramKeyProblem& problem) {
  throw std::runtime_error("program." + problem.key + ": " + problem.message);
}

}  // namespace

std::optional<std::string> outside_stroke(std::span<const double> z_mm, const model::RingParameters& model) {
  const auto position_m = [&](std::size_t i) { return z_mm[z_mm.size() == 1 ? 0 : i] * 1e-3; };
  for (std::size_t i = 0; i < model.hcs.size(); ++i) {
    const double stroke_m = model.hcs[i].stroke_m;
    if (model::within_stroke(position_m(i), stroke_m)) continue;
    bool same_everywhere = true;
    for (std::size_t j = 0; j < model.hcs.size(); ++j) {
      same_everywhere =
          same_everywhere && model.hcs[j].stroke_m == stroke_m && position_m(j) == position_m(i);
    }
    return (same_everywhere ? "" : "HCS " + std::to_string(i + 1) + ": ") +
           model::outside_stroke_message(position_m(i), stroke_m);
  }
  return std::nullopt;
}

double peristalsis_amplitude_mm(const ProgramSpec& spec, const model::RingParameters& model) {
  if (!spec.occlusion_pct) return spec.amplitude_mm;
  return *spec.occlusion_pct / 100.0 * model.hcs.front().inner_radius_m * 1e3 - spec.offset_mm;
}

std::optional<ProgramKeyProblem> stroke_problem(const ProgramSpec& spec, const model::RingParameters& model) {
  switch (spec.kind) {
    case ProgramKind::regulation: {
      if (spec.target_mm.size() != model.hcs.size()) return std::nullopt;  // the parser sized them
      if (auto problem = outside_stroke(spec.target_mm, model))
        return ProgramKeyProblem{"target_mm", *problem};
      return std::nullopt;
    }
    case ProgramKind::peristalsis: {
      // The wave spans [offset, offset + amplitude] on every HCS (the ramp only scales it down).
      const std::array<double, 1> offset_mm{spec.offset_mm};
      if (auto problem = outside_stroke(offset_mm, model)) return ProgramKeyProblem{"offset_mm", *problem};
      if (spec.occlusion_pct) {
        const double a0_mm = model.hcs.front().inner_radius_m * 1e3;
        const std::array<double, 1> peak_mm{*spec.occlusion_pct / 100.0 * a0_mm};
        std::ostringstream message;
        message << *spec.occlusion_pct << " % of a0 = " << a0_mm << " mm: ";
        if (peak_mm[0] < spec.offset_mm) {
          message << "the peak " << peak_mm[0] << " mm is below offset_mm = " << spec.offset_mm << " mm";
          return ProgramKeyProblem{"occlusion_pct", message.str()};
        }
        if (auto problem = outside_stroke(peak_mm, model))
          return ProgramKeyProblem{"occlusion_pct", message.str() + *problem};
        return std::nullopt;
      }
      const std::array<double, 1> peak_mm{spec.offset_mm + spec.amplitude_mm};
      if (auto problem = outside_stroke(peak_mm, model)) {
        return ProgramKeyProblem{"amplitude_mm",
                                 spec.offset_mm > 0.0 ? "offset_mm + amplitude_mm = " + *problem : *problem};
      }
      return std::nullopt;
    }
    case ProgramKind::preset: {
      const auto preset = model::preset_from_name(spec.preset);
      if (!preset) return std::nullopt;  // the parser only lets the known names through
      const std::array<double, 1> depth_mm{model::preset_depth_m(*preset) * 1e3};
      if (auto problem = outside_stroke(depth_mm, model)) {
        return ProgramKeyProblem{"name", "preset '" + spec.preset + "': " + *problem};
      }
      return std::nullopt;
    }
    case ProgramKind::trajectory:
    case ProgramKind::stream:
    case ProgramKind::rest:
    case ProgramKind::hold:
    case ProgramKind::identify:  // its levels stay within the stroke (excitation_level_max_kpa)
    case ProgramKind::none:
      break;
  }
  return std::nullopt;
}

ProgramBuilder::ProgramBuilder(const Configuration& configuration) : configuration_(&configuration) {}

std::shared_ptr<const model::Reference> ProgramBuilder::make_reference(
    const ProgramSpec& spec, std::span<const double> start_mm) const {
  const std::size_t n = configuration_->hcs_count();
  switch (spec.kind) {
    case ProgramKind::regulation:
      return std::make_shared<model::RegulationReference>(
          to_metres(start_mm), to_metres(spec.target_mm), spec.time_s, 0.0,
          spec.paced ? model::RegulationShape::paced : model::RegulationShape::finite_time);
    case ProgramKind::peristalsis: {
      model::PeristalsisSettings wave;
      wave.frequency_hz = spec.frequency_hz;
      wave.amplitude_m = peristalsis_amplitude_mm(spec, configuration_->model) * 1e-3;
      wave.offset_m = spec.offset_mm * 1e-3;
      wave.pattern = spec.symmetric ? model::WavePattern::symmetric : model::WavePattern::travelling;
      wave.ramp_s = spec.ramp_s;
      return std::make_shared<model::PeristalsisReference>(n, wave);
    }
    case ProgramKind::preset:
      return model::make_preset(preset_of(spec.preset), n,
                                configuration_->plant ? configuration_->plant->realism.seed : 1);
    case ProgramKind::stream:  // hold where the ring is; streamed set-points then move it (transition())
    case ProgramKind::hold:
      return std::make_shared<model::RegulationReference>(to_metres(start_mm), to_metres(start_mm), 0.5);
    case ProgramKind::rest:        // vented: the reference is the ring at rest (never tracked)
    case ProgramKind::identify: {  // open loop: the reference is the ring at rest (never tracked)
      const std::vector<double> rest_m(n, 0.0);
      return std::make_shared<model::RegulationReference>(rest_m, rest_m, 0.5);
    }
    case ProgramKind::trajectory:  // open_trajectory()
    case ProgramKind::none:
      break;
  }
  throw std::runtime_error("no program to run (type = \"none\")");
}

std::unique_ptr<model::TrajectoryStream> ProgramBuilder::open_trajectory(const ProgramSpec& spec) const {
  return model::TrajectoryStream::open(spec.trajectory_file, stroke_m(configuration_->model),
                                       trajectory_limits());
}

model::FileLimits ProgramBuilder::trajectory_limits() const {
  model::FileLimits limits;
  limits.max_bytes = static_cast<std::uint64_t>(configuration_->daemon.program.trajectory_max_mib) << 20;
  return limits;
}

control::PlanOptions ProgramBuilder::plan_options() {
  control::PlanOptions options;
  // The builder thread's report of a trajectory file that changed or broke while it ran (the control thread
  // then trips reference_file and vents).
  options.on_input_error = [](const std::string& problem) {
    std::cerr << ("rispad: the program's reference cannot be read further: " + problem + "\n");
  };
  return options;
}

namespace {
std::shared_ptr<const control::ProgramPlan> plan_or_throw(control::PlanResult result) {
  if (!result.plan) throw std::runtime_error("cannot build the controller's plan: " + result.error);
  return std::move(result.plan);
}
}  // namespace

std::shared_ptr<const model::RingParameters> ProgramBuilder::model_in_use() const {
  if (configuration_->model_in_use) return configuration_->model_in_use->get();
  return {std::shared_ptr<const model::RingParameters>(), &configuration_->model};  // not owned
}

std::shared_ptr<const IdentificationRun> ProgramBuilder::identification_run(const ProgramSpec& spec) const {
  const std::shared_ptr<const model::RingParameters> model = model_in_use();
  const LimitsConfig& limits = configuration_->daemon.limits;
  std::vector<control::Excitation> excitations;
  for (std::size_t i = 0; i < model->hcs.size(); ++i) {
    const model::HcsParameters& hcs = model->hcs[i];
    const double p_max_kpa = limits.p_max_kpa[std::min(i, limits.p_max_kpa.size() - 1)];
    excitations.emplace_back(control::excitation_level_max_kpa(p_max_kpa, hcs.stiffness_n_per_m,
                                                               hcs.bellows_area_m2, hcs.stroke_m),
                             limits.rate_limit_kpa_per_s);
  }
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < model->hcs.size(); ++i)
    if (spec.identify_hcs == 0 || spec.identify_hcs == i + 1) order.push_back(i);
  return std::make_shared<IdentificationRun>(std::move(excitations), std::move(order));
}

std::shared_ptr<const control::ProgramPlan> ProgramBuilder::make_plan(
    std::shared_ptr<const model::Reference> reference) const {
  return plan_or_throw(control::ProgramPlan::build(*model_in_use(), configuration_->controller,
                                                   std::move(reference), plan_options()));
}

std::shared_ptr<const control::ProgramPlan> ProgramBuilder::make_plan(
    std::unique_ptr<model::TrajectoryStream> stream) const {
  return plan_or_throw(control::ProgramPlan::build(*model_in_use(), configuration_->controller,
                                                   std::move(stream), plan_options()));
}

std::optional<std::string> ProgramBuilder::plan_size_problem(const model::Reference& reference) const {
  const control::ControllerConfig& controller = configuration_->controller;
  const std::int64_t samples = control::ProgramPlan::table_samples_for(controller, reference);
  const std::int64_t limit =
      control::ProgramPlan::max_samples(configuration_->hcs_count(), controller.grid_points);
  if (samples <= limit) return std::nullopt;
  std::ostringstream text;
  text << "the controller's plan needs " << samples << " samples ("
       << static_cast<double>(samples) * controller.sample_period_s << " s at "
       << controller.sample_period_s * 1e3 << " ms), above the limit of " << limit << " samples for "
       << configuration_->hcs_count() << " HCS x " << controller.grid_points << " grid points ("
       << control::ProgramPlan::kMaxTableEntries
       << " table entries): shorten the program or lengthen [loop] period_ms";
  return text.str();
}

std::optional<ProgramKeyProblem> ProgramBuilder::plan_size_problem(const ProgramSpec& spec) const {
  if (spec.kind == ProgramKind::trajectory) return std::nullopt;
  const std::vector<double> rest(configuration_->hcs_count(), 0.0);
  if (auto problem = plan_size_problem(*make_reference(spec, rest))) {
    return ProgramKeyProblem{plan_length_key(spec.kind), *problem};
  }
  return std::nullopt;
}

std::shared_ptr<const model::Reference> ProgramBuilder::checked_reference(
    const ProgramSpec& spec, std::span<const double> start_mm) const {
  if (auto problem = stroke_problem(spec, configuration_->model)) throw_problem(*problem);
  auto reference = make_reference(spec, start_mm);
  if (auto problem = plan_size_problem(*reference)) throw_problem({plan_length_key(spec.kind), *problem});
  return reference;
}

std::unique_ptr<Program> ProgramBuilder::build(const ProgramSpec& spec,
                                               std::span<const double> start_mm) const {
  auto program = std::make_unique<Program>();
  program->spec = spec;
  // Regulation ends at its prescribed time, a trajectory with its file; the periodic programs run
  // until stopped unless a duration is given.
  double end_s = std::numeric_limits<double>::infinity();
  if (spec.kind == ProgramKind::trajectory) {
    auto stream = open_trajectory(spec);
    end_s = stream->duration_s();
    program->plan = make_plan(std::move(stream));
  } else {
    program->reference = checked_reference(spec, start_mm);
    program->plan = make_plan(program->reference);
    if (spec.kind == ProgramKind::regulation) end_s = program->reference->duration_s();
    if (spec.kind == ProgramKind::identify) {
      program->identification = identification_run(spec);
      end_s = program->identification->duration_s();
    }
  }
  if (spec.duration_s > 0.0) end_s = spec.duration_s;
  program->end_s = end_s;
  if (std::isfinite(end_s) && program->plan->periodic() && program->holds_at_end()) {
    const std::size_t n = configuration_->hcs_count();
    std::vector<model::ReferenceSample> last(n);
    program->reference->sample(end_s, last);
    std::vector<double> z_m;
    z_m.reserve(last.size());
    for (const auto& sample : last) z_m.push_back(sample.z_m);
    auto hold = std::make_shared<model::RegulationReference>(z_m, z_m, configuration_->controller.horizon_s);
    program->hold_reference = hold;
    program->hold_plan = make_plan(std::move(hold));
  }
  return program;
}

double ProgramBuilder::validate(const ProgramSpec& spec) const {
  if (spec.kind == ProgramKind::trajectory) return open_trajectory(spec)->duration_s();
  const std::vector<double> rest(configuration_->hcs_count(), 0.0);
  return checked_reference(spec, rest)->duration_s();
}

std::vector<double> ProgramBuilder::reference_mm_at(const Program& program, double t_s) const {
  std::vector<model::ReferenceSample> samples(configuration_->hcs_count());
  if (program.reference) {
    program.reference->sample(t_s, samples);
  } else {
    open_trajectory(program.spec)->sample(t_s, samples);
  }
  std::vector<double> z_mm;
  z_mm.reserve(samples.size());
  for (const auto& sample : samples) z_mm.push_back(sample.z_m * 1e3);
  return z_mm;
}

std::unique_ptr<Program> ProgramBuilder::transition(std::span<const double> from_mm,
                                                    std::span<const double> to_mm, double time_s,
                                                    ProgramKind kind) const {
  auto program = std::make_unique<Program>();
  program->spec.kind = kind;
  program->spec.on_end = ProgramEnd::hold;
  program->spec.target_mm.assign(to_mm.begin(), to_mm.end());
  program->spec.time_s = time_s;
  program->reference =
      std::make_shared<model::RegulationReference>(to_metres(from_mm), to_metres(to_mm), time_s);
  program->plan = make_plan(program->reference);
  // Never "ends": it holds its target until the next program or set-point.
  return program;
}

}  // namespace rispa::daemon
