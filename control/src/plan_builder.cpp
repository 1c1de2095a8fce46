// The plan's builder: samples the reference into a window, inverts it into reference points, and sweeps the
// tracker's backward recursion per cell, either over a periodic program's whole table or over one chunk of a
// non-periodic program (program_plan.hpp says how a chunk's sweep starts).
#include "plan_builder.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "rispa/control/riccati.hpp"

namespace rispa::control {
namespace {

double pressure_for(const model::HcsParameters& h, const model::ReferenceSample& s) {
  return (h.mass_kg * s.z_ddot_m_s2 + h.damping_n_s_per_m * s.z_dot_m_s + h.stiffness_n_per_m * s.z_m) /
         h.bellows_area_m2;  // Pa
}

// Where a sweep writes the entries of the samples [first, first + count) of one cell.
struct CellEntries {
  double* fh_uff = nullptr;
  GainRow* fh_k = nullptr;
  std::int64_t first = 0;
  std::int64_t count = 0;
};

// The terminal (P, g) a backward sweep starts from, and whether P stays at P_ss on the way (stationary).
struct SweepStart {
  DesignMatrix p;
  DesignVector g;
  bool stationary;
};

// The tracker's backward recursion over samples [from, to) of one cell, from `start` at `to`; refs[k -
// refs_first] is the reference point of sample k. Writes the entries that fall in `out`; returns g at `from`.
DesignVector sweep(const CellModel& m, const ControllerConfig& c, const std::vector<RefPoint>& refs,
                   std::int64_t refs_first, const SweepStart& start, std::int64_t from, std::int64_t to,
                   const CellEntries& out) {
  const Discrete& d = m.d;
  const DesignMatrix& q = m.q;
  const RateForm& form = m.form;
  const double rw = form.input_weight;
  const double s_ss = rw + d.b.dot(m.p_ss * d.b);
  const DesignMatrix a_cl_ss = d.a - d.b * m.k_ss;
  DesignMatrix pk = start.p;
  DesignVector g = start.g;
  for (std::int64_t k = to; k-- > from;) {
    GainRow kg = m.k_ss;
    double s = s_ss;
    if (!start.stationary) {
      s = rw + d.b.dot(pk * d.b);
      kg = (d.b.transpose() * pk * d.a) / s;
    }
    const RefPoint& rp = refs[static_cast<std::size_t>(k - refs_first)];
    if (k >= out.first && k < out.first + out.count) {
      const auto at = static_cast<std::size_t>(k - out.first);
      out.fh_k[at] = law_gain(kg, form);
      out.fh_uff[at] = c.preview ? (rw * rp.b + d.b.dot(g)) / s : rp.b + kg.dot(rp.a);
    }
    if (start.stationary) {
      g = q * rp.a + a_cl_ss.transpose() * g - kg.transpose() * (rw * rp.b);
    } else {
      const DesignMatrix a_cl = d.a - d.b * kg;
      g = q * rp.a + a_cl.transpose() * g - kg.transpose() * (rw * rp.b);
      pk = q + d.a.transpose() * pk * a_cl;
      pk = (0.5 * (pk + pk.transpose())).eval();
    }
  }
  return g;
}

CellEntries entries_of(ProgramPlan::Chunk& chunk, std::size_t cell) {
  const auto offset = cell * static_cast<std::size_t>(chunk.capacity);
  return {chunk.fh_uff.data() + offset, chunk.fh_k.data() + offset, chunk.first, chunk.count};
}

}  // namespace

std::size_t PlanInput::hcs_count() const noexcept {
  return reference != nullptr ? reference->hcs_count() : stream->hcs_count();
}

double PlanInput::duration_s() const noexcept {
  return reference != nullptr ? reference->duration_s() : stream->duration_s();
}

// Not const although clang-tidy could make it so: it advances the stream it points to.
// NOLINTNEXTLINE(readability-make-member-function-const)
void PlanInput::sample(double t_s, std::span<model::ReferenceSample> out) {
  if (reference != nullptr) {
    reference->sample(t_s, out);
  } else {
    stream->sample(t_s, out);
  }
}

Horizon horizon_of(const ControllerConfig& c, double duration_s, double period_s,
                   double periodic_from_s) noexcept {
  const double dt = c.sample_period_s;
  Horizon h;
  if (period_s > 0.0 && std::isfinite(period_s)) {
    h.periodic = true;
    if (!(periodic_from_s >= 0.0) || !std::isfinite(periodic_from_s + period_s)) return h;
    // Beyond int64 samples (about 3e18) the size check refuses it anyway.
    if ((periodic_from_s + period_s) / dt > 1e15) return h;
    h.wrap_start = static_cast<std::int64_t>(std::ceil(periodic_from_s / dt - 1e-9));
    h.samples = h.wrap_start + std::max<std::int64_t>(1, std::llround(period_s / dt));
    return h;
  }
  double t_f = c.horizon_s;
  if (std::isfinite(duration_s) && duration_s > 0.0) t_f = duration_s;
  h.samples = std::max<std::int64_t>(1, std::llround(t_f / dt));
  return h;
}

PlanBuilder::PlanBuilder(std::vector<model::HcsParameters> hcs, const ControllerConfig& c, PlanInput input,
                         Horizon horizon, const PlanOptions& options)
    : hcs_(std::move(hcs)),
      config_(c),
      input_(std::move(input)),
      horizon_(horizon),
      regulation_(dynamic_cast<const model::RegulationReference*>(input_.reference)),
      f_(weight_f(c)),
      buffer_(hcs_.size()) {
  const std::int64_t span =
      horizon.periodic ? horizon.samples
                       : std::min(options.chunk_samples + options.lookahead_samples, horizon.samples);
  window_.reserve(static_cast<std::size_t>(span + 2) * hcs_.size());
  window_sampled_mm_.reserve(window_.capacity());
  refs_.reserve(static_cast<std::size_t>(span + 1));
}

std::optional<std::string> PlanBuilder::prepare() {
  cells_.clear();
  // Every HCS from its own parameters (its regulator lag too): HCS with equal parameters get equal cells.
  for (std::size_t i = 0; i < hcs_.size(); ++i) {
    const RateForm form = rate_form(config_, hcs_[i].regulator_lag_s);
    const double input_weight = form.input_weight;
    const Eigen::Matrix<double, 1, 1> r_mat = Eigen::Matrix<double, 1, 1>::Constant(input_weight);
    for (int j = 0; j < config_.grid_points; ++j) {
      CellModel m;
      m.form = form;
      m.q = weight_q(config_, hcs_[i].regulator_lag_s);
      m.d = design_discrete(hcs_[i], grid_r_mm(config_, j) * 1e-3, 0.0, config_);
      const auto dare = solve_dare<kDesignStates, 1>(m.d.a, m.d.b, m.q, r_mat);
      if (!dare.ok()) {
        std::ostringstream msg;
        msg << "HCS " << i + 1 << " at r = " << grid_r_mm(config_, j) << " mm: " << describe(dare.status);
        return msg.str();
      }
      m.p_ss = dare.value;
      m.k_ss = (m.d.b.transpose() * m.p_ss * m.d.a) / (input_weight + m.d.b.dot(m.p_ss * m.d.b));
      cells_.push_back(m);
    }
  }
  return std::nullopt;
}

void PlanBuilder::sample_through(std::int64_t last) {
  const std::size_t n = hcs_.size();
  const double dt = config_.sample_period_s;
  for (std::int64_t k = window_first_ + static_cast<std::int64_t>(window_.size() / n); k <= last; ++k) {
    const double t = static_cast<double>(k) * dt;
    input_.sample(t, buffer_);
    for (std::size_t i = 0; i < n; ++i) {
      window_sampled_mm_.push_back(buffer_[i].z_m * 1e3);
      // FH-SDRE regulation: regulate straight to the targets, with t_f = start + T. (Paced: track the path.)
      const bool straight = regulation_ != nullptr &&
                            regulation_->shape() == model::RegulationShape::finite_time &&
                            t >= regulation_->start_time_s();
      window_.push_back(straight ? model::ReferenceSample{regulation_->targets_m()[i], 0.0, 0.0}
                                 : buffer_[i]);
    }
  }
}

void PlanBuilder::forget_before(std::int64_t first) {
  if (first <= window_first_) return;
  const auto drop =
      static_cast<std::ptrdiff_t>(static_cast<std::size_t>(first - window_first_) * hcs_.size());
  window_.erase(window_.begin(), window_.begin() + drop);
  window_sampled_mm_.erase(window_sampled_mm_.begin(), window_sampled_mm_.begin() + drop);
  window_first_ = first;
}

const model::ReferenceSample& PlanBuilder::planned(std::int64_t k, std::size_t i) const noexcept {
  return window_[static_cast<std::size_t>(k - window_first_) * hcs_.size() + i];
}

RefPoint PlanBuilder::ref_point(std::size_t i, std::int64_t k) const noexcept {
  const model::HcsParameters& h = hcs_[i];
  const model::ReferenceSample& now = planned(k, i);
  const double p_now = pressure_for(h, now) * 1e-3;
  const double p_next = pressure_for(h, planned(std::min(k + 1, horizon_.samples + 1), i)) * 1e-3;
  RefPoint rp;
  rp.z_mm = now.z_m * 1e3;
  rp.a << rp.z_mm, now.z_dot_m_s * 1e3,
      h.lever_arm_m * h.bellows_area_m2 * p_now * 1e3 / h.torsional_stiffness_n_m_per_rad, 0.0, p_now;
  // Discrete inversion of the lag: p_{k+1} = alpha p_k + (1 - alpha) u_k.
  const double alpha = lag_factor(config_, h.regulator_lag_s);
  const double u = (p_next - alpha * p_now) / (1.0 - alpha);
  // Not clipped to the pressure limits: the limits bound the command u = v - d, not the design model's
  // effective pressure v, and d (the rig against the model) is unknown here. A clipped b next to the
  // unclipped pressure state of rp.a is no equilibrium of the model: the hold then settles short of a target
  // the rig can reach (a softer rig at the stroke end). The command is saturated at the end instead; clip_kpa
  // measures what the model inversion asks beyond the limits (a periodic program then tracks the bounded
  // optimum, bounded_reference.cpp).
  rp.b = u;
  rp.clip_kpa = std::abs(u - std::clamp(u, config_.pressure_min_pa * 1e-3, config_.pressure_max_pa * 1e-3));
  return rp;
}

void PlanBuilder::points(std::size_t i, std::int64_t first, std::int64_t last) {
  refs_.clear();
  for (std::int64_t k = first; k <= last; ++k) refs_.push_back(ref_point(i, k));
}

void PlanBuilder::rate_form_points(std::size_t i) {
  const RateForm form = rate_form(config_, hcs_[i].regulator_lag_s);
  for (RefPoint& point : refs_) to_rate_form(form, point);
}

void PlanBuilder::store_references(std::size_t i, std::int64_t first, std::int64_t count,
                                   std::int64_t refs_first, ProgramPlan::Chunk& out) const {
  const auto row = i * static_cast<std::size_t>(out.capacity);
  const auto grid = static_cast<std::size_t>(config_.grid_points);
  for (std::int64_t k = first; k < first + count; ++k) {
    const auto at = static_cast<std::size_t>(k - first);
    const RefPoint& rp = refs_[static_cast<std::size_t>(k - refs_first)];
    out.ref_r_mm[row + at] = rp.z_mm;
    out.ref_sampled_mm[row + at] =
        window_sampled_mm_[static_cast<std::size_t>(k - window_first_) * hcs_.size() + i];
    for (std::size_t j = 0; j < grid; ++j) {
      const std::size_t cell = i * grid + j;
      out.sdre_uff[cell * static_cast<std::size_t>(out.capacity) + at] = rp.b + cells_[cell].k_ss.dot(rp.a);
    }
  }
}

void PlanBuilder::store_hold(std::size_t i, const RefPoint& final_point, std::vector<double>& hold_uff,
                             std::vector<double>& hold_ref_mm) const {
  const auto grid = static_cast<std::size_t>(config_.grid_points);
  for (std::size_t j = 0; j < grid; ++j) {
    hold_uff[i * grid + j] = final_point.b + cells_[i * grid + j].k_ss.dot(final_point.a);
  }
  hold_ref_mm[i] = final_point.z_mm;
}

void PlanBuilder::fill_periodic(ProgramPlan::Chunk& out, std::vector<double>& hold_uff,
                                std::vector<double>& hold_ref_mm) {
  const std::int64_t n = horizon_.samples;
  const std::int64_t w = horizon_.wrap_start;
  sample_through(n + 1);
  // The horizon wraps: sample N is sample W of the next period.
  const std::size_t hcs = hcs_.size();
  for (std::size_t i = 0; i < hcs; ++i) {
    window_[static_cast<std::size_t>(n) * hcs + i] = window_[static_cast<std::size_t>(w) * hcs + i];
    window_[static_cast<std::size_t>(n + 1) * hcs + i] = window_[static_cast<std::size_t>(w + 1) * hcs + i];
  }
  out.first = 0;
  out.count = n;
  const auto grid = static_cast<std::size_t>(config_.grid_points);
  for (std::size_t i = 0; i < hcs; ++i) {
    points(i, 0, n);
    feasible_.apply(i, hcs_, config_, refs_, static_cast<std::size_t>(w));
    rate_form_points(i);
    store_references(i, 0, n, 0, out);
    store_hold(i, refs_.back(), hold_uff, hold_ref_mm);
    for (std::size_t j = 0; j < grid; ++j) {
      const std::size_t cell = i * grid + j;
      const CellModel& m = cells_[cell];
      const CellEntries entries = entries_of(out, cell);
      if (config_.periodic_terminal == PeriodicTerminal::weight_f) {
        sweep(m, config_, refs_, 0, {f_, f_ * refs_.back().a, false}, 0, n, entries);
        continue;
      }
      // Periodic solution: P = P_ss, g(t_f) = g(W) of the next period; iterate sweeps over [W, N) to the
      // fixed point, then go on backwards through the start-up [0, W).
      DesignVector g_end = m.p_ss * refs_[static_cast<std::size_t>(w)].a;
      for (int it = 0; it < 200; ++it) {
        const DesignVector g_w = sweep(m, config_, refs_, 0, {m.p_ss, g_end, true}, w, n, {});
        const double change = (g_w - g_end).norm();
        g_end = g_w;
        if (change <= 1e-12 * std::max(1.0, g_w.norm())) break;
      }
      const DesignVector g_w = sweep(m, config_, refs_, 0, {m.p_ss, g_end, true}, w, n, entries);
      sweep(m, config_, refs_, 0, {m.p_ss, g_w, true}, 0, w, entries);
    }
  }
}

void PlanBuilder::fill_chunk(std::int64_t first, std::int64_t count, std::int64_t lookahead,
                             ProgramPlan::Chunk& out, std::vector<double>& hold_uff,
                             std::vector<double>& hold_ref_mm) {
  const std::int64_t n = horizon_.samples;
  const std::int64_t end = std::min(first + count + lookahead, n);  // k1: where the sweep starts
  forget_before(first);
  sample_through(end + 1);
  out.first = first;
  out.count = std::min(count, n - first);
  const auto grid = static_cast<std::size_t>(config_.grid_points);
  for (std::size_t i = 0; i < hcs_.size(); ++i) {
    points(i, first, end);
    rate_form_points(i);
    store_references(i, first, out.count, first, out);
    if (end == n) store_hold(i, refs_.back(), hold_uff, hold_ref_mm);
    for (std::size_t j = 0; j < grid; ++j) {
      const std::size_t cell = i * grid + j;
      const CellModel& m = cells_[cell];
      const DesignVector& a_end = refs_.back().a;
      // At the program's true end the terminal weight F; before it, the stationary solution.
      const SweepStart start =
          end == n ? SweepStart{f_, f_ * a_end, false} : SweepStart{m.p_ss, m.p_ss * a_end, true};
      sweep(m, config_, refs_, first, start, first, end, entries_of(out, cell));
    }
  }
}

}  // namespace rispa::control
