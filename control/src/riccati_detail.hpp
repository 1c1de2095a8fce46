#pragma once
// The checks and the one Kronecker-form linear solve behind the Riccati solvers of riccati.cpp (discrete time)
// and continuous_riccati.cpp (continuous time, rispa-design only). Private to control/src: the public headers
// declare the solvers only, so that Eigen's decompositions are compiled here and not in every user.

#include <algorithm>
#include <cmath>
#include <complex>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "rispa/control/riccati.hpp"

namespace rispa::control::detail {

constexpr int product_size(int a, int b) { return (a == Eigen::Dynamic || b == Eigen::Dynamic) ? Eigen::Dynamic : a * b; }
constexpr int sum_size(int a, int b) { return (a == Eigen::Dynamic || b == Eigen::Dynamic) ? Eigen::Dynamic : a + b; }

template <class Derived>
double norm1(const Eigen::MatrixBase<Derived>& m) {
  return m.cwiseAbs().colwise().sum().maxCoeff();
}

template <class Derived>
bool symmetric(const Eigen::MatrixBase<Derived>& m) {
  const double scale = std::max(1.0, m.cwiseAbs().maxCoeff());
  return (m - m.transpose()).cwiseAbs().maxCoeff() <= 1e-10 * scale;
}

// Smallest eigenvalue of a symmetric matrix, and its largest magnitude.
template <class Mat>
void symmetric_extremes(const Mat& m, double& min_eig, double& max_abs) {
  if (m.rows() == 0) {
    min_eig = 0.0;
    max_abs = 0.0;
    return;
  }
  Eigen::SelfAdjointEigenSolver<Mat> es(m, Eigen::EigenvaluesOnly);
  min_eig = es.eigenvalues().minCoeff();
  max_abs = es.eigenvalues().cwiseAbs().maxCoeff();
}

template <class Mat>
RiccatiStatus check_psd(const Mat& m, RiccatiStatus not_symmetric, RiccatiStatus not_psd) {
  if (!symmetric(m)) return not_symmetric;
  double min_eig = 0.0, max_abs = 0.0;
  symmetric_extremes(Mat(0.5 * (m + m.transpose())), min_eig, max_abs);
  if (min_eig < -1e-10 * std::max(1.0, max_abs)) return not_psd;
  return RiccatiStatus::ok;
}

// What both closed forms check before using the ARE solution: F's size and values, the ARE's outcome, F symmetric
// and positive semi-definite. True when all hold; otherwise `out` carries the first failure.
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
  if (auto s = check_psd(q, RiccatiStatus::q_not_symmetric, RiccatiStatus::q_not_psd); s != RiccatiStatus::ok) return s;
  return check_pd(r);
}

// PBH test: every eigenvalue of A with Re(lambda) >= 0 (continuous) or |lambda| >= 1 (discrete) must be
// controllable, i.e. [A - lambda I, B] has full row rank.
template <int N, int M>
bool stabilisable(const Eigen::Matrix<double, N, N>& a, const Eigen::Matrix<double, N, M>& b, bool discrete) {
  using CMat = Eigen::Matrix<std::complex<double>, N, N>;
  const auto n = a.rows();
  Eigen::ComplexEigenSolver<CMat> es(CMat(a.template cast<std::complex<double>>()), false);
  if (es.info() != Eigen::Success) return false;
  const double scale = std::max(1e-300, a.norm() + b.norm());
  const CMat bbt = (b * b.transpose()).template cast<std::complex<double>>();
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::complex<double> lambda = es.eigenvalues()(i);
    const bool unstable = discrete ? std::abs(lambda) >= 1.0 - 1e-12 : lambda.real() >= -1e-12 * scale;
    if (!unstable) continue;
    CMat shifted = a.template cast<std::complex<double>>() - lambda * CMat::Identity(n, n);
    const CMat gram = shifted * shifted.adjoint() + bbt;
    Eigen::SelfAdjointEigenSolver<CMat> gs(gram, Eigen::EigenvaluesOnly);
    const double sigma_min = std::sqrt(std::max(0.0, gs.eigenvalues().minCoeff()));
    if (sigma_min <= 1e-9 * scale) return false;
  }
  return true;
}

// The n^2 x n^2 matrix of a linear matrix equation in X (n x n) written as K vec(X) = vec(C), vec stacking columns.
template <int N>
using KroneckerMatrix = Eigen::Matrix<double, product_size(N, N), product_size(N, N)>;

// Solves K vec(X) = vec(C) (small n only: K has n^4 entries) and checks the result with the equation's own
// relative residual, residual_of(X): the one solve behind the Lyapunov (K = I kron A + A kron I) and the Stein
// (K = I - A kron A) equations.
template <int N, class Residual>
Solved<Eigen::Matrix<double, N, N>> solve_kronecker(const KroneckerMatrix<N>& k, const Eigen::Matrix<double, N, N>& c,
                                                    Residual residual_of) {
  using Mat = Eigen::Matrix<double, N, N>;
  using Vec = Eigen::Matrix<double, product_size(N, N), 1>;
  Solved<Mat> out;
  const Eigen::Index n = c.rows();
  Eigen::FullPivLU<KroneckerMatrix<N>> lu(k);
  if (!lu.isInvertible()) {
    out.status = RiccatiStatus::singular_equation;
    return out;
  }
  const Vec x = lu.solve(Eigen::Map<const Vec>(c.data(), n * n));
  out.value = Eigen::Map<const Mat>(x.data(), n, n);
  out.residual = residual_of(out.value);
  if (!out.value.allFinite()) out.status = RiccatiStatus::singular_equation;
  else if (out.residual > 1e-9) out.status = RiccatiStatus::residual_too_large;
  return out;
}

}  // namespace rispa::control::detail
