// The continuous-time solvers of continuous_riccati.hpp.
#include "rispa/control/continuous_riccati.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>

#include "riccati_impl.hpp"

namespace rispa::control {
namespace {

using Mat = Eigen::MatrixXd;

double care_residual(const Mat& a, const Mat& e, const Mat& q, const Mat& p) {
  const Mat res = p * a + a.transpose() * p - p * e * p + q;
  const double scale = q.norm() + 2.0 * a.norm() * p.norm() + p.squaredNorm() * e.norm();
  return scale > 0.0 ? res.norm() / scale : 0.0;
}

}  // namespace

Solved<Mat> solve_lyapunov(const Mat& a, const Mat& c) {
  if (!a.allFinite() || !c.allFinite()) return {Mat{}, RiccatiStatus::non_finite};
  const Eigen::Index n = a.rows();
  Mat k = Mat::Zero(n * n, n * n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index l = 0; l < n; ++l) {
        k(i + j * n, l + j * n) += a(i, l);  // (I kron A)
        k(i + j * n, i + l * n) += a(j, l);  // (A kron I)
      }
  return detail::solve_kronecker<Eigen::Dynamic>(k, c, [&](const Mat& x) {
    const Mat res = a * x + x * a.transpose() - c;
    const double scale = 2.0 * a.norm() * x.norm() + c.norm();
    return scale > 0.0 ? res.norm() / scale : 0.0;
  });
}

Solved<CareSolution> solve_care(const Mat& a, const Mat& b, const Mat& q, const Mat& r) {
  Solved<CareSolution> out;
  if (auto s = detail::check_problem(a, b, q, r); s != RiccatiStatus::ok) {
    out.status = s;
    return out;
  }
  if (!detail::stabilisable(a, b, false)) {
    out.status = RiccatiStatus::not_stabilisable;
    return out;
  }
  const Eigen::Index n = a.rows();
  const Mat r_sym = 0.5 * (r + r.transpose());
  const Mat qs = 0.5 * (q + q.transpose());
  const Mat e = b * r_sym.llt().solve(b.transpose());
  Mat z(2 * n, 2 * n);  // the Hamiltonian, iterated to its sign
  z << a, -e, -qs, -a.transpose();
  bool converged = false;
  for (int iter = 0; iter < 100; ++iter) {
    Eigen::PartialPivLU<Mat> lu(z);
    const auto& lu_m = lu.matrixLU();
    double log_det = 0.0;
    bool singular = false;
    for (Eigen::Index i = 0; i < 2 * n; ++i) {
      const double d = std::abs(lu_m(i, i));
      if (!(d > 0.0) || !std::isfinite(d))
        singular = true;
      else
        log_det += std::log(d);
    }
    if (singular) break;
    const double c = std::exp(log_det / static_cast<double>(2 * n));
    const Mat z_inv = lu.inverse();
    const Mat next = 0.5 * (z / c + c * z_inv);
    if (!next.allFinite()) break;
    const double change = detail::norm1(Mat(next - z));
    z = next;
    if (change <= 1e-12 * detail::norm1(z)) {
      converged = true;
      break;
    }
  }
  if (!converged) {
    out.status = RiccatiStatus::no_stabilising_solution;
    return out;
  }
  // sign(H) [I; P] = -[I; P]  =>  [S12; S22 + I] P = -[S11 + I; S21]
  Mat lhs(2 * n, n), rhs(2 * n, n);
  lhs << z.topRightCorner(n, n), z.bottomRightCorner(n, n) + Mat::Identity(n, n);
  rhs << -(z.topLeftCorner(n, n) + Mat::Identity(n, n)), -z.bottomLeftCorner(n, n);
  Mat p = lhs.colPivHouseholderQr().solve(rhs);
  p = (0.5 * (p + p.transpose())).eval();
  if (!p.allFinite()) {
    out.status = RiccatiStatus::no_stabilising_solution;
    return out;
  }
  // Newton-Kleinman refinement: (A - E P)^T X + X (A - E P) = -(Q + P E P).
  for (int step = 0; step < 3; ++step) {
    const Mat a_cl = a - e * p;
    auto next = solve_lyapunov(Mat(a_cl.transpose()), Mat(-(qs + p * e * p)));
    if (!next.ok()) break;
    const Mat candidate = 0.5 * (next.value + next.value.transpose());
    if (care_residual(a, e, qs, candidate) > care_residual(a, e, qs, p)) break;
    p = candidate;
  }
  out.value.p = p;
  out.value.e = e;
  out.value.a_cl = a - e * p;
  out.residual = care_residual(a, e, qs, p);
  Eigen::EigenSolver<Mat> es(out.value.a_cl, false);
  const double max_re = es.eigenvalues().real().maxCoeff();
  if (!(max_re < 0.0))
    out.status = RiccatiStatus::no_stabilising_solution;
  else if (!(out.residual <= 1e-9))
    out.status = RiccatiStatus::residual_too_large;
  return out;
}

Solved<ContinuousDre> ContinuousDre::create(const Mat& a, const Mat& b, const Mat& q, const Mat& r,
                                            const Mat& f) {
  Solved<ContinuousDre> out;
  const auto care = solve_care(a, b, q, r);
  if (!detail::terminal_problem_ok(a, f, care, out)) return out;
  // D: A_cl D + D A_cl^T = E (D <= 0).
  auto d = solve_lyapunov(care.value.a_cl, care.value.e);
  if (!d.ok()) {
    out.status = d.status;
    out.residual = d.residual;
    return out;
  }
  out.value.p_ss_ = care.value.p;
  out.value.a_cl_ = care.value.a_cl;
  out.value.d_ = 0.5 * (d.value + d.value.transpose());
  out.value.w_ = 0.5 * (f + f.transpose()) - care.value.p;
  out.residual = std::max(care.residual, d.residual);
  return out;
}

Mat ContinuousDre::p(double tau) const {
  const Eigen::Index n = a_cl_.rows();
  const Mat phi = expm<Eigen::Dynamic>(Mat(a_cl_ * std::max(0.0, tau)));
  const Mat g = phi * d_ * phi.transpose() - d_;
  const Mat core = Eigen::PartialPivLU<Mat>(Mat(Mat::Identity(n, n) + g * w_)).solve(phi);
  const Mat p = p_ss_ + phi.transpose() * w_ * core;
  return 0.5 * (p + p.transpose());
}

}  // namespace rispa::control
