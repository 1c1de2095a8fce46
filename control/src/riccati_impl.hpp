#pragma once
// The definitions of riccati.hpp's templates, and the checks and the one Kronecker-form linear solve they
// share with continuous_riccati.cpp. Private: the public headers declare the solvers only, so that Eigen's
// decompositions are compiled in the few files that instantiate them (riccati.cpp for the firmware's sizes,
// continuous_riccati.cpp, and tests/control/riccati_test_sizes.cpp for the tests' own) and not in every user.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>

#include "rispa/control/riccati.hpp"

namespace rispa::control::detail {

constexpr int sum_size(int a, int b) {
  return (a == Eigen::Dynamic || b == Eigen::Dynamic) ? Eigen::Dynamic : a + b;
}

template <class Derived>
double norm1(const Eigen::MatrixBase<Derived>& m) {
  return m.cwiseAbs().colwise().sum().maxCoeff();
}

template <class Derived>
bool symmetric(const Eigen::MatrixBase<Derived>& m) {
  const double scale = std::max(1.0, m.cwiseAbs().maxCoeff());
  return (m - m.transpose()).cwiseAbs().maxCoeff() <= 1e-10 * scale;
}

// Smallest eigenvalue of a symmetric matrix, and its largest magnitude (riccati.cpp; like the other
// decompositions below, compiled once in dynamic size: they run once per plan, and a fixed-size instantiation
// per state size cost minutes of compile time).
void symmetric_extremes(const Eigen::MatrixXd& m, double& min_eig, double& max_abs);

// The largest eigenvalue magnitude of a square matrix (riccati.cpp).
double spectral_radius(const Eigen::MatrixXd& m);

template <class Mat>
RiccatiStatus check_psd(const Mat& m, RiccatiStatus not_symmetric, RiccatiStatus not_psd) {
  if (!symmetric(m)) return not_symmetric;
  double min_eig = 0.0, max_abs = 0.0;
  symmetric_extremes(Mat(0.5 * (m + m.transpose())), min_eig, max_abs);
  if (min_eig < -1e-10 * std::max(1.0, max_abs)) return not_psd;
  return RiccatiStatus::ok;
}

// What both closed forms check before using the ARE solution: F's size and values, the ARE's outcome, F
// symmetric and positive semi-definite. True when all hold; otherwise `out` carries the first failure.
template <class Solution, class Are, class MatA, class MatF>
bool terminal_problem_ok(const MatA& a, const MatF& f, const Are& are, Solved<Solution>& out) {
  if (f.rows() != a.rows() || f.cols() != a.rows()) {
    out.status = RiccatiStatus::bad_dimensions;
  } else if (!f.allFinite()) {
    out.status = RiccatiStatus::non_finite;
  } else if (!are.ok()) {
    out.status = are.status;
    out.residual = are.residual;
  } else {
    out.status = check_psd(f, RiccatiStatus::f_not_symmetric, RiccatiStatus::f_not_psd);
  }
  return out.ok();
}

template <class Mat>
RiccatiStatus check_pd(const Mat& m) {
  if (!symmetric(m)) return RiccatiStatus::r_not_symmetric;
  double min_eig = 0.0, max_abs = 0.0;
  symmetric_extremes(Mat(0.5 * (m + m.transpose())), min_eig, max_abs);
  if (!(min_eig > 1e-12 * max_abs) || !(min_eig > 0.0)) return RiccatiStatus::r_not_pd;
  return RiccatiStatus::ok;
}

template <class MatA, class MatB, class MatQ, class MatR>
RiccatiStatus check_problem(const MatA& a, const MatB& b, const MatQ& q, const MatR& r) {
  const auto n = a.rows();
  if (n < 1 || a.cols() != n || b.rows() != n || b.cols() < 1 || q.rows() != n || q.cols() != n ||
      r.rows() != b.cols() || r.cols() != b.cols()) {
    return RiccatiStatus::bad_dimensions;
  }
  if (!a.allFinite() || !b.allFinite() || !q.allFinite() || !r.allFinite()) return RiccatiStatus::non_finite;
  if (auto s = check_psd(q, RiccatiStatus::q_not_symmetric, RiccatiStatus::q_not_psd); s != RiccatiStatus::ok)
    return s;
  return check_pd(r);
}

// PBH test: every eigenvalue of A with Re(lambda) >= 0 (continuous) or |lambda| >= 1 (discrete) must be
// controllable, i.e. [A - lambda I, B] has full row rank (riccati.cpp).
bool stabilisable(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, bool discrete);

// Solves K vec(X) = vec(C) for X (n x n; K is n^2 x n^2, so small n only; vec stacks columns) by full-pivot
// LU: the one solve behind the Lyapunov (K = I kron A + A kron I) and the Stein (K = I - A kron A) equations.
// Dynamic-size and compiled once, in riccati.cpp: a fixed-size LU of K per state size cost minutes of compile
// time in every file that instantiated one, for a solve that runs once per plan.
Solved<Eigen::MatrixXd> solve_kronecker_system(const Eigen::MatrixXd& k, const Eigen::MatrixXd& c);

// solve_kronecker_system, checked with the equation's own relative residual, residual_of(X).
template <int N, class Residual>
Solved<Eigen::Matrix<double, N, N>> solve_kronecker(const Eigen::MatrixXd& k,
                                                    const Eigen::Matrix<double, N, N>& c,
                                                    Residual residual_of) {
  Solved<Eigen::Matrix<double, N, N>> out;
  Solved<Eigen::MatrixXd> x = solve_kronecker_system(k, c);
  out.status = x.status;
  if (!x.ok()) return out;
  out.value = x.value;
  out.residual = residual_of(out.value);
  if (out.residual > 1e-9) out.status = RiccatiStatus::residual_too_large;
  return out;
}

}  // namespace rispa::control::detail

namespace rispa::control {

template <int N>
Eigen::Matrix<double, N, N> expm(const Eigen::Matrix<double, N, N>& a_in) {
  using Mat = Eigen::Matrix<double, N, N>;
  constexpr std::array<double, 14> b = {64764752532480000.0,
                                        32382376266240000.0,
                                        7771770303897600.0,
                                        1187353796428800.0,
                                        129060195264000.0,
                                        10559470521600.0,
                                        670442572800.0,
                                        33522128640.0,
                                        1323241920.0,
                                        40840800.0,
                                        960960.0,
                                        16380.0,
                                        182.0,
                                        1.0};
  constexpr double theta13 = 5.371920351148152;
  const auto n = a_in.rows();
  const double norm = detail::norm1(a_in);
  int s = 0;
  if (norm > theta13) s = std::max(0, static_cast<int>(std::ceil(std::log2(norm / theta13))));
  const Mat a = a_in * std::ldexp(1.0, -s);
  const Mat ident = Mat::Identity(n, n);
  const Mat a2 = a * a;
  const Mat a4 = a2 * a2;
  const Mat a6 = a4 * a2;
  const Mat u_inner =
      a6 * (b[13] * a6 + b[11] * a4 + b[9] * a2) + b[7] * a6 + b[5] * a4 + b[3] * a2 + b[1] * ident;
  const Mat u = a * u_inner;
  const Mat v = a6 * (b[12] * a6 + b[10] * a4 + b[8] * a2) + b[6] * a6 + b[4] * a4 + b[2] * a2 + b[0] * ident;
  Mat result = Eigen::PartialPivLU<Mat>(v - u).solve(v + u);
  for (int i = 0; i < s; ++i) result = (result * result).eval();
  return result;
}

template <int N>
Solved<Eigen::Matrix<double, N, N>> solve_stein(const Eigen::Matrix<double, N, N>& a,
                                                const Eigen::Matrix<double, N, N>& c) {
  using Mat = Eigen::Matrix<double, N, N>;
  if (!a.allFinite() || !c.allFinite()) return {Mat{}, RiccatiStatus::non_finite};
  const Eigen::Index n = a.rows();
  Eigen::MatrixXd k = Eigen::MatrixXd::Identity(n * n, n * n);  // I - A kron A
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index l = 0; l < n; ++l)
        for (Eigen::Index p = 0; p < n; ++p) k(i + j * n, p + l * n) -= a(i, p) * a(j, l);
  return detail::solve_kronecker<N>(k, c, [&](const Mat& x) {
    const Mat res = x - a * x * a.transpose() - c;
    const double scale = x.norm() * (1.0 + a.squaredNorm()) + c.norm();
    return scale > 0.0 ? res.norm() / scale : 0.0;
  });
}

template <int N, int M>
double dare_residual(const Eigen::Matrix<double, N, N>& a, const Eigen::Matrix<double, N, M>& b,
                     const Eigen::Matrix<double, N, N>& q, const Eigen::Matrix<double, M, M>& r,
                     const Eigen::Matrix<double, N, N>& p) {
  const Eigen::Matrix<double, M, M> s = r + b.transpose() * p * b;
  const Eigen::Matrix<double, M, N> bpa = b.transpose() * p * a;
  const Eigen::Matrix<double, N, N> res =
      a.transpose() * p * a - bpa.transpose() * s.ldlt().solve(bpa) + q - p;
  const double scale = q.norm() + p.norm() * (1.0 + a.squaredNorm());
  return scale > 0.0 ? res.norm() / scale : 0.0;
}

template <int N, int M>
Solved<Eigen::Matrix<double, N, N>> solve_dare(const Eigen::Matrix<double, N, N>& a,
                                               const Eigen::Matrix<double, N, M>& b,
                                               const Eigen::Matrix<double, N, N>& q,
                                               const Eigen::Matrix<double, M, M>& r) {
  using Mat = Eigen::Matrix<double, N, N>;
  Solved<Mat> out;
  if (auto s = detail::check_problem(a, b, q, r); s != RiccatiStatus::ok) {
    out.status = s;
    return out;
  }
  if (!detail::stabilisable(a, b, true)) {
    out.status = RiccatiStatus::not_stabilisable;
    return out;
  }
  const Eigen::Index n = a.rows();
  const Mat ident = Mat::Identity(n, n);
  Mat ak = a;
  Mat gk = b * r.llt().solve(b.transpose());
  Mat hk = 0.5 * (q + q.transpose());
  bool converged = false;
  for (int iter = 0; iter < 60; ++iter) {
    Eigen::PartialPivLU<Mat> lu(Mat(ident + gk * hk));
    const Mat w_a = lu.solve(ak);
    const Mat w_g = lu.solve(gk);
    const Mat h_next = hk + ak.transpose() * hk * w_a;
    const Mat g_next = gk + ak * w_g * ak.transpose();
    ak = (ak * w_a).eval();
    const double change = (h_next - hk).norm();
    hk = 0.5 * (h_next + h_next.transpose());
    gk = 0.5 * (g_next + g_next.transpose());
    if (!hk.allFinite()) break;
    if (change <= 1e-14 * hk.norm()) {
      converged = true;
      break;
    }
  }
  if (!converged) {
    out.status = RiccatiStatus::no_stabilising_solution;
    return out;
  }
  out.value = hk;
  out.residual = dare_residual<N, M>(a, b, q, r, hk);
  const Eigen::Matrix<double, M, M> s = r + b.transpose() * hk * b;
  const Mat a_cl = a - b * s.ldlt().solve(Eigen::Matrix<double, M, N>(b.transpose() * hk * a));
  if (!(detail::spectral_radius(a_cl) < 1.0))
    out.status = RiccatiStatus::no_stabilising_solution;
  else if (!(out.residual <= 1e-9))
    out.status = RiccatiStatus::residual_too_large;
  return out;
}

template <int N, int M>
Solved<DiscreteDre<N, M>> DiscreteDre<N, M>::create(const Eigen::Matrix<double, N, N>& a,
                                                    const Eigen::Matrix<double, N, M>& b,
                                                    const Eigen::Matrix<double, N, N>& q,
                                                    const Eigen::Matrix<double, M, M>& r,
                                                    const Eigen::Matrix<double, N, N>& f) {
  Solved<DiscreteDre> out;
  const auto dare = solve_dare<N, M>(a, b, q, r);
  if (!detail::terminal_problem_ok(a, f, dare, out)) return out;
  const Mat& p = dare.value;
  const Eigen::Matrix<double, M, M> s = r + b.transpose() * p * b;
  const Mat a_cl = a - b * s.ldlt().solve(Eigen::Matrix<double, M, N>(b.transpose() * p * a));
  const Mat e = b * s.ldlt().solve(Eigen::Matrix<double, M, N>(b.transpose()));
  auto d = solve_stein<N>(a_cl, Mat(0.5 * (e + e.transpose())));
  if (!d.ok()) {
    out.status = d.status;
    return out;
  }
  out.value.p_ss_ = p;
  out.value.a_cl_ = a_cl;
  out.value.d_ = 0.5 * (d.value + d.value.transpose());
  out.value.w_ = 0.5 * (f + f.transpose()) - p;
  out.residual = std::max(dare.residual, d.residual);
  return out;
}

template <int N, int M>
typename DiscreteDre<N, M>::Mat DiscreteDre<N, M>::p(int steps) const {
  const Eigen::Index n = a_cl_.rows();
  Mat phi = Mat::Identity(n, n);
  Mat base = a_cl_;
  for (int k = std::max(0, steps); k > 0; k >>= 1) {  // A_cl^steps by binary powering
    if ((k & 1) != 0) phi = (phi * base).eval();
    base = (base * base).eval();
  }
  const Mat g = d_ - phi * d_ * phi.transpose();
  const Mat core = Eigen::PartialPivLU<Mat>(Mat(Mat::Identity(n, n) + g * w_)).solve(phi);
  Mat p = p_ss_ + phi.transpose() * w_ * core;
  return 0.5 * (p + p.transpose());
}

template <int N, int M>
void zoh_discretise(const Eigen::Matrix<double, N, N>& a, const Eigen::Matrix<double, N, M>& b, double dt,
                    Eigen::Matrix<double, N, N>& ad, Eigen::Matrix<double, N, M>& bd) {
  constexpr int NM = detail::sum_size(N, M);
  using Big = Eigen::Matrix<double, NM, NM>;
  const Eigen::Index n = a.rows(), m = b.cols();
  Big aug = Big::Zero(n + m, n + m);
  aug.topLeftCorner(n, n) = a * dt;
  aug.topRightCorner(n, m) = b * dt;
  const Big e = expm<NM>(aug);
  ad = e.topLeftCorner(n, n);
  bd = e.topRightCorner(n, m);
}

}  // namespace rispa::control
