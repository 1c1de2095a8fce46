#pragma once
// Riccati numerics for small systems (shared/design/model.md §4), header-only templates over the state size N
// and input size M. N and M may be fixed (the 4x4 / 5x5 HCS problems: no allocation) or Eigen::Dynamic (the
// rispa-design CLI, n <= 8, m <= 4).
//
//  * expm                 matrix exponential, Pade 13 with scaling and squaring (Higham 2005)
//  * solve_lyapunov       A X + X A^T = C                (continuous Lyapunov)
//  * solve_stein          X - A X A^T = C                (discrete Lyapunov)
//  * solve_care           stabilising solution of P A + A^T P - P B R^-1 B^T P + Q = 0
//  * solve_dare           stabilising solution of P = A^T P A - A^T P B (R + B^T P B)^-1 B^T P A + Q
//  * ContinuousDre        the finite-horizon DRE  -P' = PA + A^T P - PEP + Q, P(t_f) = F, in the closed form
//                         P(tau) = P_ss + Phi^T W (I + G W)^-1 Phi (only decaying exponentials; F - P_ss never
//                         inverted; valid for F = 0, F = P_ss and rank-deficient F)
//  * DiscreteDre          the same closed form for the sampled-data recursion (steps to go j)
//  * zoh_discretise       exact zero-order-hold discretisation of (A, B)
//
// Every solver validates its inputs (sizes, finiteness, symmetry, definiteness, stabilisability) and checks the
// residual of its result; failures come back as a RiccatiStatus, never as NaN.

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>

namespace rispa::control {

enum class RiccatiStatus {
  ok,
  bad_dimensions,
  non_finite,
  q_not_symmetric,
  q_not_psd,
  r_not_symmetric,
  r_not_pd,
  f_not_symmetric,
  f_not_psd,
  not_stabilisable,
  no_stabilising_solution,
  singular_equation,
  residual_too_large,
  negative_tau,
};

// One line naming the problem, for CLI output and logs.
constexpr const char* describe(RiccatiStatus status) noexcept {
  switch (status) {
    case RiccatiStatus::ok: return "ok";
    case RiccatiStatus::bad_dimensions: return "matrix sizes do not fit (A n x n, B n x m, Q n x n, R m x m, F n x n)";
    case RiccatiStatus::non_finite: return "a matrix entry is NaN or infinite";
    case RiccatiStatus::q_not_symmetric: return "Q is not symmetric";
    case RiccatiStatus::q_not_psd: return "Q is not positive semidefinite";
    case RiccatiStatus::r_not_symmetric: return "R is not symmetric";
    case RiccatiStatus::r_not_pd: return "R is not positive definite";
    case RiccatiStatus::f_not_symmetric: return "F is not symmetric";
    case RiccatiStatus::f_not_psd: return "F is not positive semidefinite";
    case RiccatiStatus::not_stabilisable: return "(A, B) is not stabilisable";
    case RiccatiStatus::no_stabilising_solution:
      return "the Riccati equation has no stabilising solution ((Q, A) has an unobservable mode on the stability "
             "boundary)";
    case RiccatiStatus::singular_equation: return "the linear (Lyapunov/Stein) equation is singular";
    case RiccatiStatus::residual_too_large: return "the solution's residual is too large (ill-conditioned problem)";
    case RiccatiStatus::negative_tau: return "negative time-to-go";
  }
  return "unknown error";
}

template <class T>
struct Solved {
  T value{};
  RiccatiStatus status = RiccatiStatus::ok;
  double residual = 0.0;  // relative residual of the equation solved
  [[nodiscard]] bool ok() const noexcept { return status == RiccatiStatus::ok; }
};

namespace detail {

constexpr int product_size(int a, int b) { return (a == Eigen::Dynamic || b == Eigen::Dynamic) ? Eigen::Dynamic : a * b; }
constexpr int sum_size(int a, int b) { return (a == Eigen::Dynamic || b == Eigen::Dynamic) ? Eigen::Dynamic : a + b; }

template <class Derived>
bool all_finite(const Eigen::MatrixBase<Derived>& m) {
  return m.allFinite();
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
  if (!all_finite(a) || !all_finite(b) || !all_finite(q) || !all_finite(r)) return RiccatiStatus::non_finite;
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

}  // namespace detail

// ---- Matrix exponential ----------------------------------------------------------------------------------------
template <class Derived>
Eigen::Matrix<double, Derived::RowsAtCompileTime, Derived::ColsAtCompileTime> expm(const Eigen::MatrixBase<Derived>& a_in) {
  using Mat = Eigen::Matrix<double, Derived::RowsAtCompileTime, Derived::ColsAtCompileTime>;
  constexpr double b[] = {64764752532480000.0, 32382376266240000.0, 7771770303897600.0, 1187353796428800.0,
                          129060195264000.0,   10559470521600.0,    670442572800.0,     33522128640.0,
                          1323241920.0,        40840800.0,          960960.0,           16380.0,
                          182.0,               1.0};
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
  const Mat u_inner = a6 * (b[13] * a6 + b[11] * a4 + b[9] * a2) + b[7] * a6 + b[5] * a4 + b[3] * a2 + b[1] * ident;
  const Mat u = a * u_inner;
  const Mat v = a6 * (b[12] * a6 + b[10] * a4 + b[8] * a2) + b[6] * a6 + b[4] * a4 + b[2] * a2 + b[0] * ident;
  Mat result = Eigen::PartialPivLU<Mat>(v - u).solve(v + u);
  for (int i = 0; i < s; ++i) result = (result * result).eval();
  return result;
}

// ---- Lyapunov and Stein equations (Kronecker form; small n only) ----------------------------------------------
// A X + X A^T = C
template <int N>
Solved<Eigen::Matrix<double, N, N>> solve_lyapunov(const Eigen::Matrix<double, N, N>& a,
                                                   const Eigen::Matrix<double, N, N>& c) {
  using Mat = Eigen::Matrix<double, N, N>;
  constexpr int N2 = detail::product_size(N, N);
  using Big = Eigen::Matrix<double, N2, N2>;
  using Vec = Eigen::Matrix<double, N2, 1>;
  Solved<Mat> out;
  const Eigen::Index n = a.rows();
  if (!a.allFinite() || !c.allFinite()) {
    out.status = RiccatiStatus::non_finite;
    return out;
  }
  Big k = Big::Zero(n * n, n * n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index l = 0; l < n; ++l) {
        k(i + j * n, l + j * n) += a(i, l);  // (I kron A)
        k(i + j * n, i + l * n) += a(j, l);  // (A kron I)
      }
  Vec rhs(n * n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i) rhs(i + j * n) = c(i, j);
  Eigen::FullPivLU<Big> lu(k);
  if (!lu.isInvertible()) {
    out.status = RiccatiStatus::singular_equation;
    return out;
  }
  const Vec x = lu.solve(rhs);
  out.value = Mat::Zero(n, n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i) out.value(i, j) = x(i + j * n);
  const Mat res = a * out.value + out.value * a.transpose() - c;
  const double scale = 2.0 * a.norm() * out.value.norm() + c.norm();
  out.residual = scale > 0.0 ? res.norm() / scale : 0.0;
  if (!out.value.allFinite()) out.status = RiccatiStatus::singular_equation;
  else if (out.residual > 1e-9) out.status = RiccatiStatus::residual_too_large;
  return out;
}

// X - A X A^T = C
template <int N>
Solved<Eigen::Matrix<double, N, N>> solve_stein(const Eigen::Matrix<double, N, N>& a,
                                                const Eigen::Matrix<double, N, N>& c) {
  using Mat = Eigen::Matrix<double, N, N>;
  constexpr int N2 = detail::product_size(N, N);
  using Big = Eigen::Matrix<double, N2, N2>;
  using Vec = Eigen::Matrix<double, N2, 1>;
  Solved<Mat> out;
  const Eigen::Index n = a.rows();
  if (!a.allFinite() || !c.allFinite()) {
    out.status = RiccatiStatus::non_finite;
    return out;
  }
  Big k = Big::Identity(n * n, n * n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index l = 0; l < n; ++l)
        for (Eigen::Index p = 0; p < n; ++p) k(i + j * n, p + l * n) -= a(i, p) * a(j, l);
  Vec rhs(n * n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i) rhs(i + j * n) = c(i, j);
  Eigen::FullPivLU<Big> lu(k);
  if (!lu.isInvertible()) {
    out.status = RiccatiStatus::singular_equation;
    return out;
  }
  const Vec x = lu.solve(rhs);
  out.value = Mat::Zero(n, n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i) out.value(i, j) = x(i + j * n);
  const Mat res = out.value - a * out.value * a.transpose() - c;
  const double scale = out.value.norm() * (1.0 + a.squaredNorm()) + c.norm();
  out.residual = scale > 0.0 ? res.norm() / scale : 0.0;
  if (!out.value.allFinite()) out.status = RiccatiStatus::singular_equation;
  else if (out.residual > 1e-9) out.status = RiccatiStatus::residual_too_large;
  return out;
}

// ---- Continuous algebraic Riccati equation ------------------------------------------------------------------
template <int N>
struct CareSolution {
  Eigen::Matrix<double, N, N> p;      // stabilising solution
  Eigen::Matrix<double, N, N> a_cl;   // A - E P
  Eigen::Matrix<double, N, N> e;      // B R^-1 B^T
};

template <int N, int M>
double care_residual(const Eigen::Matrix<double, N, N>& a, const Eigen::Matrix<double, N, N>& e,
                     const Eigen::Matrix<double, N, N>& q, const Eigen::Matrix<double, N, N>& p) {
  const Eigen::Matrix<double, N, N> res = p * a + a.transpose() * p - p * e * p + q;
  const double scale = q.norm() + 2.0 * a.norm() * p.norm() + p.squaredNorm() * e.norm();
  return scale > 0.0 ? res.norm() / scale : 0.0;
}

// Matrix sign function of the Hamiltonian (determinant-scaled Newton iteration), the stable invariant subspace,
// then Newton-Kleinman refinement steps (each a Lyapunov solve) and a residual and closed-loop check.
template <int N, int M>
Solved<CareSolution<N>> solve_care(const Eigen::Matrix<double, N, N>& a, const Eigen::Matrix<double, N, M>& b,
                                   const Eigen::Matrix<double, N, N>& q, const Eigen::Matrix<double, M, M>& r) {
  using Mat = Eigen::Matrix<double, N, N>;
  constexpr int N2 = detail::sum_size(N, N);
  using Ham = Eigen::Matrix<double, N2, N2>;
  using Tall = Eigen::Matrix<double, N2, N>;
  Solved<CareSolution<N>> out;
  if (auto s = detail::check_problem(a, b, q, r); s != RiccatiStatus::ok) {
    out.status = s;
    return out;
  }
  if (!detail::stabilisable<N, M>(a, b, false)) {
    out.status = RiccatiStatus::not_stabilisable;
    return out;
  }
  const Eigen::Index n = a.rows();
  const Eigen::Matrix<double, M, M> r_sym = 0.5 * (r + r.transpose());
  const Mat qs = 0.5 * (q + q.transpose());
  const Mat e = b * r_sym.llt().solve(b.transpose());
  Ham z(2 * n, 2 * n);
  z << a, -e, -qs, -a.transpose();
  bool converged = false;
  for (int iter = 0; iter < 100; ++iter) {
    Eigen::PartialPivLU<Ham> lu(z);
    const auto& lu_m = lu.matrixLU();
    double log_det = 0.0;
    bool singular = false;
    for (Eigen::Index i = 0; i < 2 * n; ++i) {
      const double d = std::abs(lu_m(i, i));
      if (!(d > 0.0) || !std::isfinite(d)) singular = true;
      else log_det += std::log(d);
    }
    if (singular) break;
    const double c = std::exp(log_det / static_cast<double>(2 * n));
    const Ham z_inv = lu.inverse();
    const Ham next = 0.5 * (z / c + c * z_inv);
    if (!next.allFinite()) break;
    const double change = detail::norm1(Ham(next - z));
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
  Tall lhs(2 * n, n), rhs(2 * n, n);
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
    auto next = solve_lyapunov<N>(Mat(a_cl.transpose()), Mat(-(qs + p * e * p)));
    if (!next.ok()) break;
    const Mat candidate = 0.5 * (next.value + next.value.transpose());
    if (care_residual<N, M>(a, e, qs, candidate) > care_residual<N, M>(a, e, qs, p)) break;
    p = candidate;
  }
  out.value.p = p;
  out.value.e = e;
  out.value.a_cl = a - e * p;
  out.residual = care_residual<N, M>(a, e, qs, p);
  Eigen::EigenSolver<Mat> es(out.value.a_cl, false);
  const double max_re = es.eigenvalues().real().maxCoeff();
  if (!(max_re < 0.0)) out.status = RiccatiStatus::no_stabilising_solution;
  else if (!(out.residual <= 1e-9)) out.status = RiccatiStatus::residual_too_large;
  return out;
}

// ---- Discrete algebraic Riccati equation ----------------------------------------------------------------------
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

// Structure-preserving doubling algorithm (quadratic convergence), residual and closed-loop check.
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
  if (!detail::stabilisable<N, M>(a, b, true)) {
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
  Eigen::EigenSolver<Mat> es(a_cl, false);
  const double rho = es.eigenvalues().cwiseAbs().maxCoeff();
  if (!(rho < 1.0)) out.status = RiccatiStatus::no_stabilising_solution;
  else if (!(out.residual <= 1e-9)) out.status = RiccatiStatus::residual_too_large;
  return out;
}

// ---- Finite-horizon DRE, continuous time, closed form ---------------------------------------------------------
template <int N, int M>
class ContinuousDre {
 public:
  using Mat = Eigen::Matrix<double, N, N>;

  static Solved<ContinuousDre> create(const Eigen::Matrix<double, N, N>& a, const Eigen::Matrix<double, N, M>& b,
                                      const Eigen::Matrix<double, N, N>& q, const Eigen::Matrix<double, M, M>& r,
                                      const Eigen::Matrix<double, N, N>& f) {
    Solved<ContinuousDre> out;
    const auto care = solve_care<N, M>(a, b, q, r);
    if (!detail::terminal_problem_ok(a, f, care, out)) return out;
    // D: A_cl D + D A_cl^T = E (D <= 0).
    auto d = solve_lyapunov<N>(care.value.a_cl, care.value.e);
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

  // P at time-to-go tau >= 0 (tau < 0 is the caller's error; it is clamped to 0 here).
  [[nodiscard]] Mat p(double tau) const {
    const Eigen::Index n = a_cl_.rows();
    const Mat phi = expm(Mat(a_cl_ * std::max(0.0, tau)));
    const Mat g = phi * d_ * phi.transpose() - d_;
    const Mat core = Eigen::PartialPivLU<Mat>(Mat(Mat::Identity(n, n) + g * w_)).solve(Mat(phi));
    Mat p = p_ss_ + phi.transpose() * w_ * core;
    return 0.5 * (p + p.transpose());
  }

  [[nodiscard]] const Mat& p_ss() const noexcept { return p_ss_; }
  [[nodiscard]] const Mat& a_cl() const noexcept { return a_cl_; }

 private:
  Mat p_ss_, a_cl_, d_, w_;
};

// ---- Finite-horizon DRE, discrete time (sampled data), closed form --------------------------------------------
// P_{N-j} = P_ss + (A_cl^j)^T W (I + G_j W)^-1 A_cl^j,  G_j = D - A_cl^j D (A_cl^j)^T,  D - A_cl D A_cl^T = B S^-1 B^T,
// S = R + B^T P_ss B, W = F - P_ss: the exact solution of the Riccati difference equation with P_N = F.
template <int N, int M>
class DiscreteDre {
 public:
  using Mat = Eigen::Matrix<double, N, N>;

  static Solved<DiscreteDre> create(const Eigen::Matrix<double, N, N>& a, const Eigen::Matrix<double, N, M>& b,
                                    const Eigen::Matrix<double, N, N>& q, const Eigen::Matrix<double, M, M>& r,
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

  // P with `steps` samples to go (0 gives F).
  [[nodiscard]] Mat p(int steps) const {
    const Eigen::Index n = a_cl_.rows();
    Mat phi = Mat::Identity(n, n);
    Mat base = a_cl_;
    for (int k = std::max(0, steps); k > 0; k >>= 1) {  // A_cl^steps by binary powering
      if (k & 1) phi = (phi * base).eval();
      base = (base * base).eval();
    }
    const Mat g = d_ - phi * d_ * phi.transpose();
    const Mat core = Eigen::PartialPivLU<Mat>(Mat(Mat::Identity(n, n) + g * w_)).solve(phi);
    Mat p = p_ss_ + phi.transpose() * w_ * core;
    return 0.5 * (p + p.transpose());
  }

  [[nodiscard]] const Mat& p_ss() const noexcept { return p_ss_; }
  [[nodiscard]] const Mat& a_cl() const noexcept { return a_cl_; }

 private:
  Mat p_ss_, a_cl_, d_, w_;
};

// ---- Exact zero-order-hold discretisation ---------------------------------------------------------------------
template <int N, int M>
void zoh_discretise(const Eigen::Matrix<double, N, N>& a, const Eigen::Matrix<double, N, M>& b, double dt,
                    Eigen::Matrix<double, N, N>& ad, Eigen::Matrix<double, N, M>& bd) {
  constexpr int NM = detail::sum_size(N, M);
  using Big = Eigen::Matrix<double, NM, NM>;
  const Eigen::Index n = a.rows(), m = b.cols();
  Big aug = Big::Zero(n + m, n + m);
  aug.topLeftCorner(n, n) = a * dt;
  aug.topRightCorner(n, m) = b * dt;
  const Big e = expm(aug);
  ad = e.topLeftCorner(n, n);
  bd = e.topRightCorner(n, m);
}

}  // namespace rispa::control
