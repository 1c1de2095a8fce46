#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "plan_builder.hpp"

namespace rispa::control {
namespace {

constexpr std::size_t kMaxBoundedSamples =
    500;  // the bounded fit is O(N^2) per iteration: long periods skip it

// Saturation-aware reference for a periodic program: the input sequence u in [u_min, u_max]^N that minimises
// sum (r_k - z_k)^2 over one period of the periodic steady state of the sampled design model (bounded least
// squares, accelerated projected gradient on the circulant response), and the periodic state it produces.
// The tracker then follows this feasible (x*, u*) pair instead of the model inversion, which asks for
// negative pressures (or more than u_max) at 0.5-1 Hz.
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
  auto response = [&](const std::vector<double>& in,
                      std::vector<double>& out) {  // r_k = sum_j h[(k-j) mod n] u_j
    for (std::size_t k = 0; k < n; ++k) {
      const double* row = hh.data() + (k + n - 1);  // row[-j] = h[(k - j) mod n]
      double acc = 0.0;
      for (std::size_t j = 0; j < n; ++j) acc += *(row - j) * in[j];
      out[k] = acc;
    }
  };
  auto adjoint = [&](const std::vector<double>& in,
                     std::vector<double>& out) {  // out_j = sum_k h[(k-j) mod n] in_k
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

}  // namespace

bool FeasibleReferences::reuse(std::size_t i, const std::vector<model::HcsParameters>& hcs,
                               const std::vector<double>& z, std::vector<double>& u,
                               std::vector<DesignVector>& xs) const {
  const std::size_t m = z.size();
  for (const Solved& prev : solved_) {
    if (!(hcs[prev.hcs] == hcs[i])) continue;
    for (std::size_t shift = 0; shift < m; ++shift) {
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
      return true;
    }
  }
  return false;
}

void FeasibleReferences::apply(std::size_t i, const std::vector<model::HcsParameters>& hcs,
                               const ControllerConfig& c, std::vector<RefPoint>& refs, std::size_t w) {
  const std::size_t n = refs.size() - 1;  // refs[0..N]
  const std::size_t m = n - w;            // the repeating samples [W, N)
  bool clipped = false;
  for (std::size_t k = w; k <= n; ++k) {
    clipped = clipped || refs[k].clip_kpa > 0.02 * (c.pressure_max_pa - c.pressure_min_pa) * 1e-3;
  }
  if (!clipped || !c.saturation_aware || m > kMaxBoundedSamples) return;
  // The model inversion needs pressures outside the limits: follow the best feasible periodic motion over
  // the repeating samples [W, N) (a start-up before W keeps the inversion; the command saturates).
  std::vector<double> z(m), u(m);
  for (std::size_t k = 0; k < m; ++k) {
    z[k] = refs[w + k].z_mm;
    u[k] = std::clamp(refs[w + k].b, c.pressure_min_pa * 1e-3, c.pressure_max_pa * 1e-3);  // a feasible start
  }
  std::vector<DesignVector> xs;
  bool solved = reuse(i, hcs, z, u, xs);
  if (!solved) {
    const Discrete mid = discretise(hcs[i], 0.5 * (c.grid_r_min_m + c.grid_r_max_m), 0.0, c);
    solved = bounded_reference(mid, z, c.pressure_min_pa * 1e-3, c.pressure_max_pa * 1e-3, u, xs);
    if (solved) solved_.push_back({i, z, u, xs});
  }
  if (!solved) return;
  // State reference: the feasible motion's velocity, angle and pressure, but the wanted position z itself
  // (measured: tracking z rather than the fitted r* is 0.1-0.2 mm better on a 10 %-off plant).
  for (std::size_t k = 0; k <= m; ++k) {
    RefPoint& rp = refs[w + k];
    const double z_k = rp.a(0);
    rp.a = xs[k];
    rp.a(0) = z_k;
    rp.b = u[k % m];
  }
}

}  // namespace rispa::control
