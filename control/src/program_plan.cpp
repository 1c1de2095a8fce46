#include "rispa/control/program_plan.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include <Eigen/LU>

#include "rispa/control/riccati.hpp"
#include "rispa/model/hcs_dynamics.hpp"
#include "rispa/model/reference.hpp"
#include "rispa/model/ring_parameters.hpp"

namespace rispa::control {
namespace {

constexpr double kMinLagS = 1e-4;  // lag_s = 0 is modelled as a 0.1 ms lag (e^{-dt/lag} ~ 0 at 50 Hz)
constexpr std::size_t kMaxBoundedSamples = 500;  // the bounded fit is O(N^2) per iteration: long periods skip it

double effective_lag(double lag_s) { return std::max(lag_s, kMinLagS); }

DesignMatrix weight_q(const ControllerConfig& c) {
  DesignVector d;
  d << c.q_r, c.q_v, c.q_theta, c.q_omega, 0.0;
  return d.asDiagonal();
}

DesignMatrix weight_f(const ControllerConfig& c) {
  DesignVector d;
  d << c.f, c.f_v, c.q_theta, c.q_omega, 0.0;
  return d.asDiagonal();
}

// Reference state a = [z, z', theta_ss(p_ref), 0, p_ref] and input b (controller units) from model inversion.
struct RefPoint {
  DesignVector a = DesignVector::Zero();
  double b = 0.0;
  double z_mm = 0.0;
  double clip_kpa = 0.0;  // how far the inversion's input was outside the limits
};

double pressure_for(const model::HcsParameters& h, const model::ReferenceSample& s) {
  return (h.mass_kg * s.z_ddot_m_s2 + h.damping_n_s_per_m * s.z_dot_m_s + h.stiffness_n_per_m * s.z_m) /
         h.bellows_area_m2;  // Pa
}

}  // namespace

DesignModel design_model(const model::HcsParameters& hcs, double r_m, double theta_dot_rad_s, double lag_s) {
  const model::HcsDynamics dyn(hcs);
  model::HcsState x = model::HcsState::Zero();
  x(model::kRadial) = r_m;
  x(model::kAngleRate) = theta_dot_rad_s;
  const model::HcsMatrix a_si = dyn.sdc_a(x);
  const model::HcsInputVector b_si = dyn.sdc_b(x);
  // x_c = S x with S = diag(1e3, 1e3, 1, 1); u_c = 1e-3 u.
  Eigen::Vector4d s(1e3, 1e3, 1.0, 1.0);
  DesignModel m;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) m.a(i, j) = s(i) * a_si(i, j) / s(j);
    m.a(i, 4) = s(i) * b_si(i) * 1e3;
  }
  const double lag = effective_lag(lag_s);
  m.a(4, 4) = -1.0 / lag;
  m.b(4) = 1.0 / lag;
  return m;
}

namespace {

struct Discrete {
  DesignMatrix a;
  DesignVector b;
};

Discrete discretise(const model::HcsParameters& hcs, double r_m, double theta_dot, const ControllerConfig& c) {
  const DesignModel m = design_model(hcs, r_m, theta_dot, c.regulator_lag_s);
  Discrete d;
  Eigen::Matrix<double, kDesignStates, 1> bd;
  zoh_discretise<kDesignStates, 1>(m.a, m.b, c.sample_period_s, d.a, bd);
  d.b = bd;
  return d;
}


// Saturation-aware reference for a periodic program: the input sequence u in [u_min, u_max]^N that minimises
// sum (r_k - z_k)^2 over one period of the periodic steady state of the sampled design model (bounded least
// squares, accelerated projected gradient on the circulant response), and the periodic state it produces.
// The tracker then follows this feasible (x*, u*) pair instead of the model inversion, which asks for negative
// pressures (or more than u_max) at 0.5-1 Hz.
bool bounded_reference(const Discrete& d, const std::vector<double>& z_mm, double u_min, double u_max,
                       std::vector<double>& u, std::vector<DesignVector>& x) {
  const std::size_t n = z_mm.size();
  // Periodic impulse response of r: h[j] = sum_m r-response at j + m N.
  std::vector<double> h(n, 0.0);
  DesignVector xi = d.b;
  for (std::size_t k = 1; k < 200000; ++k) {
    h[k % n] += xi(0);
    xi = (d.a * xi).eval();
    if (k >= n && xi.norm() < 1e-14 * d.b.norm()) break;
  }
  double l1 = 0.0;
  for (double v : h) l1 += std::abs(v);
  if (!(l1 > 0.0)) return false;
  const double step = 1.0 / (l1 * l1);
  // hh[m] = h[(m - (n - 1)) mod n] for m in [0, 2n - 1): circular products without a modulo.
  std::vector<double> hh(2 * n - 1);
  for (std::size_t m = 0; m < 2 * n - 1; ++m) hh[m] = h[(m + 1) % n];
  auto response = [&](const std::vector<double>& in, std::vector<double>& out) {  // r_k = sum_j h[(k-j) mod n] u_j
    for (std::size_t k = 0; k < n; ++k) {
      const double* row = hh.data() + (k + n - 1);  // row[-j] = h[(k - j) mod n]
      double acc = 0.0;
      for (std::size_t j = 0; j < n; ++j) acc += *(row - j) * in[j];
      out[k] = acc;
    }
  };
  auto adjoint = [&](const std::vector<double>& in, std::vector<double>& out) {  // out_j = sum_k h[(k-j) mod n] in_k
    for (std::size_t j = 0; j < n; ++j) {
      const double* row = hh.data() + (n - 1 - j);  // row[k] = h[(k - j) mod n]
      double acc = 0.0;
      for (std::size_t k = 0; k < n; ++k) acc += row[k] * in[k];
      out[j] = acc;
    }
  };
  std::vector<double> y = u, u_prev = u, r(n), grad(n);
  double t = 1.0;
  for (int it = 0; it < 3000; ++it) {
    response(y, r);
    for (std::size_t k = 0; k < n; ++k) r[k] -= z_mm[k];
    adjoint(r, grad);
    u_prev = u;
    for (std::size_t k = 0; k < n; ++k) u[k] = std::clamp(y[k] - step * grad[k], u_min, u_max);
    const double t_next = 0.5 * (1.0 + std::sqrt(1.0 + 4.0 * t * t));
    double change = 0.0, scale = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      y[k] = u[k] + (t - 1.0) / t_next * (u[k] - u_prev[k]);
      change = std::max(change, std::abs(u[k] - u_prev[k]));
      scale = std::max(scale, std::abs(u[k]));
    }
    t = t_next;
    if (it > 50 && change < 1e-7 * std::max(1.0, scale)) break;
  }
  // Periodic steady state: x_0 = (I - A^N)^-1 sum_k A^(N-1-k) B u_k.
  DesignVector acc = DesignVector::Zero();
  DesignMatrix an = DesignMatrix::Identity();
  for (std::size_t k = 0; k < n; ++k) {
    acc = (d.a * acc + d.b * u[k]).eval();
    an = (d.a * an).eval();
  }
  x.assign(n + 1, DesignVector::Zero());
  x[0] = (DesignMatrix::Identity() - an).partialPivLu().solve(acc);
  for (std::size_t k = 0; k < n; ++k) x[k + 1] = d.a * x[k] + d.b * u[k];
  return x[0].allFinite();
}

// The samples a plan covers: [0, N), a periodic one repeating [W, N) (samples = 0: not plannable).
struct Horizon {
  bool periodic = false;
  std::int64_t wrap_start = 0;  // W
  std::int64_t samples = 0;     // N
};

Horizon horizon_of(const ControllerConfig& c, const model::Reference& reference) noexcept {
  const double dt = c.sample_period_s;
  const double period = reference.period_s();
  Horizon h;
  if (period > 0.0 && std::isfinite(period)) {
    h.periodic = true;
    const double startup_s = reference.periodic_from_s();
    if (!(startup_s >= 0.0) || startup_s + period > ProgramPlan::kMaxProgramS) return h;
    h.wrap_start = static_cast<std::int64_t>(std::ceil(startup_s / dt - 1e-9));
    h.samples = h.wrap_start + std::max<std::int64_t>(1, std::llround(period / dt));
    return h;
  }
  double t_f = c.horizon_s;
  if (std::isfinite(reference.duration_s()) && reference.duration_s() > 0.0) t_f = reference.duration_s();
  h.samples = std::max<std::int64_t>(1, std::llround(std::min(t_f, ProgramPlan::kMaxProgramS) / dt));
  return h;
}

}  // namespace

bool online_gain(const model::HcsParameters& hcs, const ControllerConfig& config, double r_m, double theta_dot_rad_s,
                 int steps_to_go, GainRow& gain) noexcept {
  const Discrete d = discretise(hcs, r_m, theta_dot_rad_s, config);
  const Eigen::Matrix<double, 1, 1> r_w = Eigen::Matrix<double, 1, 1>::Constant(config.r);
  const auto dre = DiscreteDre<kDesignStates, 1>::create(d.a, d.b, weight_q(config), r_w, weight_f(config));
  if (!dre.ok()) return false;
  const DesignMatrix p = steps_to_go <= 0 ? dre.value.p_ss() : dre.value.p(steps_to_go - 1);
  const double s = config.r + d.b.dot(p * d.b);
  gain = (d.b.transpose() * p * d.a) / s;
  return gain.allFinite();
}

struct PlanBuilder {
  static PlanResult build(const std::vector<model::HcsParameters>& hcs, const ControllerConfig& c,
                          const model::Reference& reference);
};

PlanResult ProgramPlan::build(const model::RingParameters& m, const ControllerConfig& c,
                              const model::Reference& reference) {
  return PlanBuilder::build(m.hcs, c, reference);
}

PlanResult ProgramPlan::build(const std::vector<model::HcsParameters>& hcs, const ControllerConfig& c,
                              const model::Reference& reference) {
  return PlanBuilder::build(hcs, c, reference);
}

std::int64_t ProgramPlan::horizon_samples_for(const ControllerConfig& config, const model::Reference& reference) noexcept {
  return horizon_of(config, reference).samples;
}

std::int64_t ProgramPlan::max_samples(std::size_t hcs_count, int grid_points) noexcept {
  const auto cells = static_cast<std::int64_t>(hcs_count) * std::max(grid_points, 1);
  return cells > 0 ? kMaxTableEntries / cells : kMaxTableEntries;
}

PlanResult PlanBuilder::build(const std::vector<model::HcsParameters>& hcs, const ControllerConfig& c,
                              const model::Reference& reference) {
  const auto started = std::chrono::steady_clock::now();
  PlanResult result;
  if (auto error = validate(c)) {
    result.error = "controller configuration: " + *error;
    return result;
  }
  if (hcs.empty()) {
    result.error = "the model has no HCS";
    return result;
  }
  if (reference.hcs_count() != hcs.size()) {
    result.error = "the reference has " + std::to_string(reference.hcs_count()) + " HCS, the model " +
                   std::to_string(hcs.size());
    return result;
  }
  for (std::size_t i = 0; i < hcs.size(); ++i) {
    if (auto e = model::validate(hcs[i])) {
      result.error = "HCS " + std::to_string(i + 1) + ": " + e->field + ": " + e->message;
      return result;
    }
  }

  std::shared_ptr<ProgramPlan> plan(new ProgramPlan());
  ProgramPlan& p = *plan;
  p.hcs_ = hcs;
  p.config_ = c;
  const double dt = c.sample_period_s;
  const std::size_t n_hcs = hcs.size();
  const int grid = c.grid_points;

  // ---- Horizon ----
  const auto* regulation = dynamic_cast<const model::RegulationReference*>(&reference);
  const Horizon horizon = horizon_of(c, reference);
  if (horizon.samples == 0) {
    result.error = "the periodic reference's start-up plus one period exceeds " +
                   std::to_string(static_cast<int>(ProgramPlan::kMaxProgramS)) + " s";
    return result;
  }
  const std::int64_t sample_limit = ProgramPlan::max_samples(hcs.size(), c.grid_points);
  if (horizon.samples > sample_limit) {
    result.error = "the plan needs " + std::to_string(horizon.samples) + " samples, above the limit of " +
                   std::to_string(sample_limit) + " for " + std::to_string(hcs.size()) + " HCS x " +
                   std::to_string(c.grid_points) + " grid points (" +
                   std::to_string(ProgramPlan::kMaxTableEntries) + " table entries)";
    return result;
  }
  const std::int64_t n = horizon.samples;
  p.periodic_ = horizon.periodic;
  p.wrap_start_ = horizon.wrap_start;
  p.samples_ = n;
  const auto n_sz = static_cast<std::size_t>(n);
  const auto w_sz = static_cast<std::size_t>(p.wrap_start_);
  const std::size_t period_sz = n_sz - w_sz;  // the repeating samples of a periodic program

  // ---- References, sampled at the loop times (samples 0..N, plus one ahead for the lag inversion) ----
  std::vector<model::ReferenceSample> buf(n_hcs);
  std::vector<std::vector<model::ReferenceSample>> ref(n_sz + 2, std::vector<model::ReferenceSample>(n_hcs));
  for (std::size_t k = 0; k < n_sz + 2; ++k) {
    const double t = static_cast<double>(k) * dt;
    reference.sample(t, buf);
    if (regulation != nullptr && regulation->shape() == model::RegulationShape::finite_time &&
        t >= regulation->start_time_s()) {
      // FH-SDRE regulation: regulate straight to the targets, with t_f = start + T. (Paced: track the path.)
      for (std::size_t i = 0; i < n_hcs; ++i) buf[i] = {regulation->targets_m()[i], 0.0, 0.0};
    }
    ref[k] = buf;
  }
  if (p.periodic_) {  // the horizon wraps: sample N is sample W of the next period
    ref[n_sz] = ref[w_sz];
    ref[n_sz + 1] = ref[w_sz + 1];
  }
  const double alpha = std::exp(-dt / effective_lag(c.regulator_lag_s));
  auto ref_point = [&](std::size_t i, std::size_t k) {
    const model::HcsParameters& h = hcs[i];
    const double p_now = pressure_for(h, ref[k][i]) * 1e-3;
    const double p_next = pressure_for(h, ref[std::min(k + 1, n_sz + 1)][i]) * 1e-3;
    RefPoint rp;
    rp.z_mm = ref[k][i].z_m * 1e3;
    rp.a << rp.z_mm, ref[k][i].z_dot_m_s * 1e3, h.lever_arm_m * h.bellows_area_m2 * p_now * 1e3 /
                                                      h.torsional_stiffness_n_m_per_rad,
        0.0, p_now;
    // Discrete inversion of the lag: p_{k+1} = alpha p_k + (1 - alpha) u_k.
    const double u = (p_next - alpha * p_now) / (1.0 - alpha);
    rp.b = std::clamp(u, c.pressure_min_pa * 1e-3, c.pressure_max_pa * 1e-3);
    rp.clip_kpa = std::abs(rp.b - u);
    return rp;
  };

  const std::size_t cells = n_hcs * static_cast<std::size_t>(grid);
  p.fh_uff_.assign(cells * n_sz, 0.0);
  p.sdre_uff_.assign(cells * n_sz, 0.0);
  p.k_ss_.assign(cells, GainRow::Zero());
  p.hold_uff_.assign(cells, 0.0);
  p.kf_phi_.assign(cells, EstimatorMatrix::Zero());
  p.kf_gamma_.assign(cells, EstimatorVector::Zero());
  p.ref_r_mm_.assign(n_hcs * (n_sz + 1), 0.0);
  p.ref_u_kpa_.assign(n_hcs * (n_sz + 1), 0.0);

  const DesignMatrix q = weight_q(c);
  const DesignMatrix f = weight_f(c);
  const double rw = c.r;
  std::vector<RefPoint> refs(n_sz + 1);
  struct SolvedReference {
    std::size_t hcs;
    std::vector<double> z, u;
    std::vector<DesignVector> x;
  };
  std::vector<SolvedReference> solved_refs;
  // FH gains of the cell being built; each cell keeps only the samples from which its gains differ from its
  // first one (a long regulation or trajectory plan varies in its last seconds only).
  std::vector<GainRow> k_cell(n_sz);
  struct GainSuffix {
    std::size_t start = 0;  // gains [0, start] equal the first one
    std::vector<GainRow> from_start;
  };
  std::vector<GainSuffix> k_suffix(cells);
  std::int64_t gain_start = n;

  for (std::size_t i = 0; i < n_hcs; ++i) {
    bool clipped = false;
    for (std::size_t k = 0; k <= n_sz; ++k) {
      refs[k] = ref_point(i, k);
      if (k >= w_sz) clipped = clipped || refs[k].clip_kpa > 0.02 * (c.pressure_max_pa - c.pressure_min_pa) * 1e-3;
    }
    if (p.periodic_ && clipped && c.saturation_aware && period_sz <= kMaxBoundedSamples) {
      // The model inversion needs pressures outside the limits: follow the best feasible periodic motion over
      // the repeating samples [W, N) (a start-up before W keeps the clamped inversion).
      const Discrete mid = discretise(hcs[i], 0.5 * (c.grid_r_min_m + c.grid_r_max_m), 0.0, c);
      const std::size_t m = period_sz;
      std::vector<double> z(m), u(m);
      for (std::size_t k = 0; k < m; ++k) {
        z[k] = refs[w_sz + k].z_mm;
        u[k] = refs[w_sz + k].b;
      }
      std::vector<DesignVector> xs;
      bool solved = false;
      // A travelling wave on identical HCS is one problem shifted in time: reuse a solved one.
      for (const SolvedReference& prev : solved_refs) {
        if (!(hcs[prev.hcs] == hcs[i])) continue;
        for (std::size_t shift = 0; shift < m && !solved; ++shift) {
          bool same = true;
          for (std::size_t k = 0; k < m && same; ++k)
            same = std::abs(prev.z[(k + shift) % m] - z[k]) <= 1e-9 * (1.0 + std::abs(z[k]));
          if (!same) continue;
          xs.resize(m + 1);
          for (std::size_t k = 0; k < m; ++k) {
            u[k] = prev.u[(k + shift) % m];
            xs[k] = prev.x[(k + shift) % m];
          }
          xs[m] = xs[0];
          solved = true;
        }
        if (solved) break;
      }
      if (!solved && bounded_reference(mid, z, c.pressure_min_pa * 1e-3, c.pressure_max_pa * 1e-3, u, xs)) {
        solved_refs.push_back({i, z, u, xs});
        solved = true;
      }
      if (solved) {
        // State reference: the feasible motion's velocity, angle and pressure, but the wanted position z itself
        // (measured: tracking z rather than the fitted r* is 0.1-0.2 mm better on a 10 %-off plant).
        for (std::size_t k = 0; k <= m; ++k) {
          RefPoint& rp = refs[w_sz + k];
          const double z_k = rp.a(0);
          rp.a = xs[k];
          rp.a(0) = z_k;
          rp.b = u[k % m];
        }
      }
    }
    for (std::size_t k = 0; k <= n_sz; ++k) {
      p.ref_r_mm_[i * (n_sz + 1) + k] = refs[k].z_mm;
      p.ref_u_kpa_[i * (n_sz + 1) + k] = refs[k].b;
    }
    for (int j = 0; j < grid; ++j) {
      const std::size_t cell = p.cell(i, j);
      const double r_m = p.grid_r_mm(j) * 1e-3;
      const Discrete d = discretise(hcs[i], r_m, 0.0, c);
      const Eigen::Matrix<double, 1, 1> r_mat = Eigen::Matrix<double, 1, 1>::Constant(rw);
      const auto dare = solve_dare<kDesignStates, 1>(d.a, d.b, q, r_mat);
      if (!dare.ok()) {
        std::ostringstream msg;
        msg << "HCS " << i + 1 << " at r = " << p.grid_r_mm(j) << " mm: " << describe(dare.status);
        result.error = msg.str();
        return result;
      }
      const DesignMatrix& p_ss = dare.value;
      const GainRow k_ss = (d.b.transpose() * p_ss * d.a) / (rw + d.b.dot(p_ss * d.b));
      p.k_ss_[cell] = k_ss;
      for (std::size_t k = 0; k < n_sz; ++k) p.sdre_uff_[cell * n_sz + k] = refs[k].b + k_ss.dot(refs[k].a);
      p.hold_uff_[cell] = refs[n_sz].b + k_ss.dot(refs[n_sz].a);

      // ---- Finite-horizon backward recursion with the tracker's g ----
      // Backward over samples [from, to), from the terminal (P, g) at `to`; returns g at `from`.
      auto sweep = [&](const DesignMatrix& p_end, const DesignVector& g_end, bool stationary, std::size_t from,
                       std::size_t to) {
        DesignMatrix pk = p_end;
        DesignVector g = g_end;
        for (std::size_t kk = to; kk-- > from;) {
          GainRow kg;
          double s;
          if (stationary) {
            kg = k_ss;
            s = rw + d.b.dot(p_ss * d.b);
          } else {
            s = rw + d.b.dot(pk * d.b);
            kg = (d.b.transpose() * pk * d.a) / s;
          }
          k_cell[kk] = kg;
          const RefPoint& rp = refs[kk];
          p.fh_uff_[cell * n_sz + kk] = c.preview ? (rw * rp.b + d.b.dot(g)) / s : rp.b + kg.dot(rp.a);
          const DesignMatrix a_cl = d.a - d.b * kg;
          g = q * rp.a + a_cl.transpose() * g - kg.transpose() * (rw * rp.b);
          if (!stationary) {
            pk = q + d.a.transpose() * pk * a_cl;
            pk = (0.5 * (pk + pk.transpose())).eval();
          }
        }
        return g;
      };
      if (p.periodic_ && c.periodic_terminal == PeriodicTerminal::cost_to_go) {
        // Periodic solution: P = P_ss, g(t_f) = g(W) of the next period; iterate sweeps over [W, N) to the fixed
        // point, then go on backwards through the start-up [0, W).
        DesignVector g_end = p_ss * refs[w_sz].a;
        for (int it = 0; it < 200; ++it) {
          const DesignVector g_w = sweep(p_ss, g_end, true, w_sz, n_sz);
          const double change = (g_w - g_end).norm();
          g_end = g_w;
          if (change <= 1e-12 * std::max(1.0, g_w.norm())) break;
        }
        const DesignVector g_w = sweep(p_ss, g_end, true, w_sz, n_sz);
        sweep(p_ss, g_w, true, 0, w_sz);
      } else {
        sweep(f, DesignVector(f * refs[n_sz].a), false, 0, n_sz);
      }
      // Gains equal to the earliest one to 1e-12 need not be stored.
      const GainRow& first = k_cell[0];
      std::size_t start = 0;
      for (std::size_t kk = 0; kk < n_sz; ++kk) {
        if ((k_cell[kk] - first).norm() > 1e-12 * first.norm()) break;
        start = kk;
      }
      k_suffix[cell].start = start;
      k_suffix[cell].from_start.assign(k_cell.begin() + static_cast<std::ptrdiff_t>(start), k_cell.end());
      gain_start = std::min(gain_start, static_cast<std::int64_t>(start));

      // ---- Estimator model: [x5, d], d entering like the pressure ----
      const DesignModel m = design_model(hcs[i], r_m, 0.0, c.regulator_lag_s);
      EstimatorMatrix a6 = EstimatorMatrix::Zero();
      a6.topLeftCorner<kDesignStates, kDesignStates>() = m.a;
      a6.block<kDesignStates, 1>(0, kDesignStates) = m.a.block<kDesignStates, 1>(0, 4);
      a6(4, 5) = 0.0;
      EstimatorVector b6 = EstimatorVector::Zero();
      b6.head<kDesignStates>() = m.b;
      zoh_discretise<kEstimatorStates, 1>(a6, b6, dt, p.kf_phi_[cell], p.kf_gamma_[cell]);
    }
  }
  p.gain_start_ = gain_start;
  const std::size_t stored = n_sz - static_cast<std::size_t>(gain_start);
  p.fh_k_.assign(cells * stored, GainRow::Zero());
  for (std::size_t cell = 0; cell < cells; ++cell) {
    const GainSuffix& g = k_suffix[cell];
    for (std::size_t kk = 0; kk < stored; ++kk) {
      const std::size_t sample = static_cast<std::size_t>(gain_start) + kk;
      p.fh_k_[cell * stored + kk] = sample <= g.start ? g.from_start.front() : g.from_start[sample - g.start];
    }
  }

  EstimatorVector qd;
  qd << std::pow(c.kf_position_noise_m * 1e3, 2), std::pow(c.kf_velocity_noise_m_s * 1e3, 2), 1e-12, 1e-10,
      std::pow(c.kf_pressure_noise_pa * 1e-3, 2), std::pow(c.kf_disturbance_walk_pa * 1e-3, 2);
  p.kf_q_ = qd.asDiagonal();
  p.kf_r_ = std::pow(c.kf_sensor_noise_m * 1e3, 2);
  p.build_time_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  result.plan = std::move(plan);
  return result;
}

double ProgramPlan::grid_r_mm(int j) const noexcept {
  const double lo = config_.grid_r_min_m * 1e3, hi = config_.grid_r_max_m * 1e3;
  return lo + (hi - lo) * static_cast<double>(j) / static_cast<double>(config_.grid_points - 1);
}

std::int64_t ProgramPlan::table_index(std::int64_t sample, bool& hold) const noexcept {
  hold = false;
  if (sample < 0) return 0;
  if (periodic_) return sample < samples_ ? sample : wrap_start_ + (sample - wrap_start_) % (samples_ - wrap_start_);
  if (sample >= samples_) {
    hold = true;
    return samples_ - 1;
  }
  return sample;
}

void ProgramPlan::grid_gains(std::size_t hcs, std::int64_t sample, int j, ControlMode mode,
                             TickGains& out) const noexcept {
  bool hold = false;
  const auto k = static_cast<std::size_t>(table_index(sample, hold));
  const std::size_t c = cell(hcs, j);
  const auto n = static_cast<std::size_t>(samples_);
  if (hold) {
    out.k = k_ss_[c];
    out.u_ff_kpa = hold_uff_[c];
  } else if (mode == ControlMode::sdre) {
    out.k = k_ss_[c];
    out.u_ff_kpa = sdre_uff_[c * n + k];
  } else {
    const auto start = static_cast<std::size_t>(gain_start_);
    const std::size_t stored = n - start;
    out.k = fh_k_[c * stored + (k > start ? k - start : 0)];
    out.u_ff_kpa = fh_uff_[c * n + k];
  }
}

void ProgramPlan::gains(std::size_t hcs, std::int64_t sample, double r_mm, ControlMode mode,
                        TickGains& out) const noexcept {
  const double lo = config_.grid_r_min_m * 1e3, hi = config_.grid_r_max_m * 1e3;
  const double h = (hi - lo) / static_cast<double>(config_.grid_points - 1);
  const double pos = std::clamp((std::isfinite(r_mm) ? r_mm : lo) - lo, 0.0, hi - lo) / h;
  const int j = std::min(static_cast<int>(pos), config_.grid_points - 2);
  const double w = pos - static_cast<double>(j);
  TickGains g0, g1;
  grid_gains(hcs, sample, j, mode, g0);
  grid_gains(hcs, sample, j + 1, mode, g1);
  out.k.noalias() = (1.0 - w) * g0.k + w * g1.k;
  out.u_ff_kpa = (1.0 - w) * g0.u_ff_kpa + w * g1.u_ff_kpa;
}

void ProgramPlan::estimator_model(std::size_t hcs, double r_mm, EstimatorMatrix& phi,
                                  EstimatorVector& gamma) const noexcept {
  const double lo = config_.grid_r_min_m * 1e3, hi = config_.grid_r_max_m * 1e3;
  const double h = (hi - lo) / static_cast<double>(config_.grid_points - 1);
  const double pos = std::clamp((std::isfinite(r_mm) ? r_mm : lo) - lo, 0.0, hi - lo) / h;
  const int j = std::min(static_cast<int>(pos), config_.grid_points - 2);
  const double w = pos - static_cast<double>(j);
  const std::size_t c = cell(hcs, j);
  phi.noalias() = (1.0 - w) * kf_phi_[c] + w * kf_phi_[c + 1];
  gamma.noalias() = (1.0 - w) * kf_gamma_[c] + w * kf_gamma_[c + 1];
}

double ProgramPlan::reference_r_mm(std::size_t hcs, std::int64_t sample) const noexcept {
  bool hold = false;
  auto k = static_cast<std::size_t>(table_index(sample, hold));
  if (hold) k = static_cast<std::size_t>(samples_);
  return ref_r_mm_[hcs * static_cast<std::size_t>(samples_ + 1) + k];
}

double ProgramPlan::reference_u_kpa(std::size_t hcs, std::int64_t sample) const noexcept {
  bool hold = false;
  auto k = static_cast<std::size_t>(table_index(sample, hold));
  if (hold) k = static_cast<std::size_t>(samples_);
  return ref_u_kpa_[hcs * static_cast<std::size_t>(samples_ + 1) + k];
}

}  // namespace rispa::control
