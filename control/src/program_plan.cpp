// The plan's construction (checks, the first chunk, the builder thread) and its lookups on the control
// thread.
#include "rispa/control/program_plan.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <optional>

#include "plan_builder.hpp"
#include "rispa/model/reference.hpp"
#include "rispa/model/reference_stream.hpp"
#include "rispa/model/ring_parameters.hpp"

namespace rispa::control {

void ProgramPlan::Chunk::allocate(std::size_t cells, std::size_t hcs, std::int64_t samples) {
  capacity = samples;
  const auto n = static_cast<std::size_t>(samples);
  fh_uff.assign(cells * n, 0.0);
  fh_k.assign(cells * n, GainRow::Zero());
  sdre_uff.assign(cells * n, 0.0);
  ref_r_mm.assign(hcs * n, 0.0);
  ref_sampled_mm.assign(hcs * n, 0.0);
}

// Checks, sizes and fills a plan: the steps of the three build() overloads.
struct PlanFactory {
  static PlanResult make(const std::vector<model::HcsParameters>& hcs, const ControllerConfig& c,
                         PlanInput input, const PlanOptions& options, bool whole);
  static std::optional<std::string> check(const std::vector<model::HcsParameters>& hcs,
                                          const ControllerConfig& c, const PlanInput& input,
                                          const PlanOptions& options, const Horizon& horizon);
};

std::optional<std::string> PlanFactory::check(const std::vector<model::HcsParameters>& hcs,
                                              const ControllerConfig& c, const PlanInput& input,
                                              const PlanOptions& options, const Horizon& horizon) {
  if (auto error = validate(c)) return "controller configuration: " + *error;
  if (hcs.empty()) return std::string("the model has no HCS");
  if (input.hcs_count() != hcs.size()) {
    return "the reference has " + std::to_string(input.hcs_count()) + " HCS, the model " +
           std::to_string(hcs.size());
  }
  for (std::size_t i = 0; i < hcs.size(); ++i) {
    if (auto e = model::validate(hcs[i]))
      return "HCS " + std::to_string(i + 1) + ": " + e->field + ": " + e->message;
  }
  if (options.chunk_samples < 1 || options.lookahead_samples < 0 || options.ring_slots < 2) {
    return std::string(
        "plan options: chunk_samples >= 1, lookahead_samples >= 0 and ring_slots >= 2 are needed");
  }
  if (horizon.periodic) {
    if (horizon.samples == 0)
      return std::string("the periodic reference's start-up plus one period is not finite");
    const std::int64_t limit = ProgramPlan::max_samples(hcs.size(), c.grid_points);
    if (horizon.samples > limit) {
      return "the plan needs " + std::to_string(horizon.samples) + " samples, above the limit of " +
             std::to_string(limit) + " for " + std::to_string(hcs.size()) + " HCS x " +
             std::to_string(c.grid_points) + " grid points (" +
             std::to_string(ProgramPlan::kMaxTableEntries) + " table entries)";
    }
  }
  return std::nullopt;
}

PlanResult PlanFactory::make(const std::vector<model::HcsParameters>& hcs, const ControllerConfig& c,
                             PlanInput input, const PlanOptions& options, bool whole) {
  const auto started = std::chrono::steady_clock::now();
  PlanResult result;
  const Horizon horizon = horizon_of(c, input.duration_s(), input.period_s(), input.periodic_from_s());
  if (auto error = check(hcs, c, input, options, horizon)) {
    result.error = *error;
    return result;
  }
  std::shared_ptr<ProgramPlan> plan(new ProgramPlan());
  ProgramPlan& p = *plan;
  p.hcs_ = hcs;
  p.config_ = c;
  p.options_ = options;
  p.periodic_ = horizon.periodic;
  p.samples_ = horizon.samples;
  p.wrap_start_ = horizon.wrap_start;
  const std::size_t cells = hcs.size() * static_cast<std::size_t>(c.grid_points);
  auto builder = std::make_unique<PlanBuilder>(hcs, c, std::move(input), horizon, options);
  if (auto error = builder->prepare()) {
    result.error = *error;
    return result;
  }
  p.k_ss_.clear();
  for (const CellModel& m : builder->cells()) p.k_ss_.push_back(law_gain(m.k_ss, m.form));
  p.hold_uff_.assign(cells, 0.0);
  p.hold_ref_mm_.assign(hcs.size(), 0.0);
  p.estimator_ = EstimatorModel(hcs, c);

  // A periodic table is one chunk; a non-periodic plan has ceil(N / C) chunks, all in the ring when built
  // whole.
  p.chunk_samples_ = horizon.periodic ? horizon.samples : std::min(options.chunk_samples, horizon.samples);
  const std::int64_t chunks = (horizon.samples + p.chunk_samples_ - 1) / p.chunk_samples_;
  p.slot_count_ =
      static_cast<std::size_t>(whole || chunks <= options.ring_slots ? chunks : options.ring_slots);
  p.slots_ = std::make_unique<ProgramPlan::Slot[]>(p.slot_count_);  // NOLINT(*-avoid-c-arrays): see slots_
  for (std::size_t s = 0; s < p.slot_count_; ++s)
    p.slots_[s].chunk.allocate(cells, hcs.size(), p.chunk_samples_);
  try {
    if (horizon.periodic) {
      builder->fill_periodic(p.slots_[0].chunk, p.hold_uff_, p.hold_ref_mm_);
      p.slots_[0].index.store(0, std::memory_order_release);
    } else {
      // What the ring holds now; the builder thread (if any) goes on from there.
      const auto now =
          static_cast<std::int64_t>(p.slot_count_ == static_cast<std::size_t>(chunks) ? chunks : 1);
      for (std::int64_t j = 0; j < now; ++j) {
        ProgramPlan::Slot& slot = p.slots_[static_cast<std::size_t>(j)];
        builder->fill_chunk(j * p.chunk_samples_, p.chunk_samples_, options.lookahead_samples, slot.chunk,
                            p.hold_uff_, p.hold_ref_mm_);
        slot.index.store(j, std::memory_order_release);
      }
      if (now < chunks) {
        p.builder_ = std::move(builder);
        p.build_time_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
        p.builder_thread_ = std::thread([&p] { p.run_builder(); });
        result.plan = std::move(plan);
        return result;
      }
    }
  } catch (const std::exception& error) {
    result.error = error.what();
    return result;
  }
  p.final_ready_.store(true, std::memory_order_release);
  p.build_time_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  result.plan = std::move(plan);
  return result;
}

void ProgramPlan::run_builder() noexcept {
  const std::int64_t chunks = (samples_ + chunk_samples_ - 1) / chunk_samples_;
  const auto slots = static_cast<std::int64_t>(slot_count_);
  const std::chrono::microseconds idle{1000};
  try {
    for (std::int64_t j = 1; j < chunks && !stop_.load(std::memory_order_relaxed);) {
      // The slot of chunk j held chunk j - slots: free once the control thread is past it.
      if (j - slots >= consumer_chunk_.load(std::memory_order_acquire)) {
        std::this_thread::sleep_for(idle);
        continue;
      }
      for (auto waited = std::chrono::microseconds{0}; waited < options_.builder_delay && !stop_.load();
           waited += idle) {
        std::this_thread::sleep_for(idle);
      }
      Slot& slot = slots_[static_cast<std::size_t>(j % slots)];
      builder_->fill_chunk(j * chunk_samples_, chunk_samples_, options_.lookahead_samples, slot.chunk,
                           hold_uff_, hold_ref_mm_);
      if (j == chunks - 1) final_ready_.store(true, std::memory_order_release);
      slot.index.store(j, std::memory_order_release);
      ++j;
    }
  } catch (const std::exception& error) {
    // Told first, then published: whoever sees input_failed() also sees the report (the contract of the
    // header).
    if (options_.on_input_error) {
      try {
        options_.on_input_error(error.what());
      } catch (...) {  // the report is best effort: the fault is what counts
      }
    }
    input_failed_.store(true, std::memory_order_release);
  }
}

ProgramPlan::~ProgramPlan() {
  stop_.store(true, std::memory_order_relaxed);
  if (builder_thread_.joinable()) builder_thread_.join();
}

PlanResult ProgramPlan::build(const model::RingParameters& m, const ControllerConfig& c,
                              const model::Reference& reference) {
  return build(m.hcs, c, reference);
}

PlanResult ProgramPlan::build(const std::vector<model::HcsParameters>& hcs, const ControllerConfig& c,
                              const model::Reference& reference, const PlanOptions& options) {
  PlanInput input;
  input.reference = &reference;
  return PlanFactory::make(hcs, c, std::move(input), options, true);
}

PlanResult ProgramPlan::build(const model::RingParameters& m, const ControllerConfig& c,
                              std::shared_ptr<const model::Reference> reference, const PlanOptions& options) {
  if (!reference) return {nullptr, "no reference"};
  PlanInput input;
  input.reference = reference.get();
  input.owner = std::move(reference);
  return PlanFactory::make(m.hcs, c, std::move(input), options, false);
}

PlanResult ProgramPlan::build(const model::RingParameters& m, const ControllerConfig& c,
                              std::unique_ptr<model::ReferenceStream> reference, const PlanOptions& options) {
  if (!reference) return {nullptr, "no reference"};
  PlanInput input;
  input.stream = std::move(reference);
  return PlanFactory::make(m.hcs, c, std::move(input), options, false);
}

std::int64_t ProgramPlan::table_samples_for(const ControllerConfig& config,
                                            const model::Reference& reference) noexcept {
  const Horizon h =
      horizon_of(config, reference.duration_s(), reference.period_s(), reference.periodic_from_s());
  return h.periodic ? h.samples : 0;
}

std::int64_t ProgramPlan::max_samples(std::size_t hcs_count, int grid_points) noexcept {
  const auto cells = static_cast<std::int64_t>(hcs_count) * std::max(grid_points, 1);
  return cells > 0 ? kMaxTableEntries / cells : kMaxTableEntries;
}

std::int64_t ProgramPlan::sample_at(double t_s) const noexcept {
  return static_cast<std::int64_t>(std::llround(t_s / sample_period_s()));
}

std::int64_t ProgramPlan::table_index(std::int64_t sample, bool& hold) const noexcept {
  hold = false;
  if (sample < 0) return 0;
  if (periodic_)
    return sample < samples_ ? sample : wrap_start_ + (sample - wrap_start_) % (samples_ - wrap_start_);
  if (sample >= samples_) {
    hold = true;
    return samples_ - 1;
  }
  return sample;
}

const ProgramPlan::Chunk* ProgramPlan::chunk_of(std::int64_t k) const noexcept {
  const std::int64_t j = k / chunk_samples_;
  // A chunk the consumer has passed may be being overwritten: never read it (the consumer is this thread).
  if (builder_ && j < consumer_chunk_.load(std::memory_order_relaxed)) return nullptr;
  const Slot& slot = slots_[static_cast<std::size_t>(j) % slot_count_];
  return slot.index.load(std::memory_order_acquire) == j ? &slot.chunk : nullptr;
}

bool ProgramPlan::ready(std::int64_t sample) const noexcept {
  bool hold = false;
  const std::int64_t k = table_index(sample, hold);
  // Past the end only the hold entries are needed: every chunk may be built.
  const std::int64_t j = hold ? (samples_ - 1) / chunk_samples_ : k / chunk_samples_;
  if (!periodic_ && j > consumer_chunk_.load(std::memory_order_relaxed)) {
    consumer_chunk_.store(j, std::memory_order_release);
  }
  if (hold) return final_ready_.load(std::memory_order_acquire);
  return chunk_of(k) != nullptr;
}

void ProgramPlan::grid_gains(const Chunk* chunk, std::int64_t k, bool hold, std::size_t c, ControlMode mode,
                             TickGains& out) const noexcept {
  if (hold) {
    out.k = k_ss_[c];
    out.u_ff_kpa = hold_uff_[c];
    return;
  }
  const auto at = c * static_cast<std::size_t>(chunk->capacity) + static_cast<std::size_t>(k - chunk->first);
  if (mode == ControlMode::sdre) {
    out.k = k_ss_[c];
    out.u_ff_kpa = chunk->sdre_uff[at];
  } else {
    out.k = chunk->fh_k[at];
    out.u_ff_kpa = chunk->fh_uff[at];
  }
}

bool ProgramPlan::gains(std::size_t hcs, std::int64_t sample, double r_mm, ControlMode mode,
                        TickGains& out) const noexcept {
  bool hold = false;
  const std::int64_t k = table_index(sample, hold);
  const Chunk* chunk = hold ? nullptr : chunk_of(k);
  if (hold ? !final_ready_.load(std::memory_order_acquire) : chunk == nullptr) {
    out = TickGains{};
    return false;
  }
  const GridPosition g = grid_position(config_, r_mm);
  TickGains g0, g1;
  grid_gains(chunk, k, hold, cell(hcs, g.j), mode, g0);
  grid_gains(chunk, k, hold, cell(hcs, g.j + 1), mode, g1);
  out.k.noalias() = (1.0 - g.w) * g0.k + g.w * g1.k;
  out.u_ff_kpa = (1.0 - g.w) * g0.u_ff_kpa + g.w * g1.u_ff_kpa;
  return true;
}

double ProgramPlan::reference_r_mm(std::size_t hcs, std::int64_t sample) const noexcept {
  bool hold = false;
  const std::int64_t k = table_index(sample, hold);
  if (hold) return final_ready_.load(std::memory_order_acquire) ? hold_ref_mm_[hcs] : std::nan("");
  const Chunk* chunk = chunk_of(k);
  if (chunk == nullptr) return std::nan("");
  return chunk->ref_r_mm[hcs * static_cast<std::size_t>(chunk->capacity) +
                         static_cast<std::size_t>(k - chunk->first)];
}

double ProgramPlan::sampled_reference_mm(std::size_t hcs, std::int64_t sample) const noexcept {
  bool hold = false;
  const std::int64_t k = table_index(sample, hold);
  const Chunk* chunk = chunk_of(k);
  if (chunk == nullptr) return std::nan("");
  const auto at =
      hcs * static_cast<std::size_t>(chunk->capacity) + static_cast<std::size_t>(k - chunk->first);
  return chunk->ref_sampled_mm[at];
}

}  // namespace rispa::control
