#pragma once
// Riccati numerics of the controller's sampled-data design, over the state size N and input size M.
// Declarations only: the definitions are compiled once, in control/src/riccati.cpp, for the sizes the
// firmware uses (a size not instantiated there fails to link). Fixed sizes do not allocate.
//
//  * expm                 matrix exponential, Pade 13 with scaling and squaring (Higham 2005)
//  * solve_stein          X - A X A^T = C                (discrete Lyapunov)
//  * solve_dare           stabilising solution of P = A^T P A - A^T P B (R + B^T P B)^-1 B^T P A + Q
//  * DiscreteDre          the finite-horizon solution of the Riccati difference equation in the closed form
//                         P_{N-j} = P_ss + (A_cl^j)^T W (I + G_j W)^-1 A_cl^j (only decaying powers; F - P_ss
//                         never inverted; valid for F = 0, F = P_ss and rank-deficient F)
//  * zoh_discretise       exact zero-order-hold discretisation of (A, B)
//
// The continuous-time solvers (Lyapunov, CARE, the continuous DRE), which only rispa-design uses, are in
// continuous_riccati.hpp (library rispa::continuous_riccati).
//
// Every solver validates its inputs (sizes, finiteness, symmetry, definiteness, stabilisability) and checks
// the residual of its result; failures come back as a RiccatiStatus, never as NaN.

#include <Eigen/Core>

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
    case RiccatiStatus::ok:
      return "ok";
    case RiccatiStatus::bad_dimensions:
      return "matrix sizes do not fit (A n x n, B n x m, Q n x n, R m x m, F n x n)";
    case RiccatiStatus::non_finite:
      return "a matrix entry is NaN or infinite";
    case RiccatiStatus::q_not_symmetric:
      return "Q is not symmetric";
    case RiccatiStatus::q_not_psd:
      return "Q is not positive semidefinite";
    case RiccatiStatus::r_not_symmetric:
      return "R is not symmetric";
    case RiccatiStatus::r_not_pd:
      return "R is not positive definite";
    case RiccatiStatus::f_not_symmetric:
      return "F is not symmetric";
    case RiccatiStatus::f_not_psd:
      return "F is not positive semidefinite";
    case RiccatiStatus::not_stabilisable:
      return "(A, B) is not stabilisable";
    case RiccatiStatus::no_stabilising_solution:
      return "the Riccati equation has no stabilising solution ((Q, A) has an unobservable mode on the "
             "stability "
             "boundary)";
    case RiccatiStatus::singular_equation:
      return "the linear (Lyapunov/Stein) equation is singular";
    case RiccatiStatus::residual_too_large:
      return "the solution's residual is too large (ill-conditioned problem)";
    case RiccatiStatus::negative_tau:
      return "negative time-to-go";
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

template <int N>
Eigen::Matrix<double, N, N> expm(const Eigen::Matrix<double, N, N>& a);

// X - A X A^T = C (Kronecker form: small n only).
template <int N>
Solved<Eigen::Matrix<double, N, N>> solve_stein(const Eigen::Matrix<double, N, N>& a,
                                                const Eigen::Matrix<double, N, N>& c);

// Structure-preserving doubling algorithm (quadratic convergence), residual and closed-loop check.
template <int N, int M>
Solved<Eigen::Matrix<double, N, N>> solve_dare(const Eigen::Matrix<double, N, N>& a,
                                               const Eigen::Matrix<double, N, M>& b,
                                               const Eigen::Matrix<double, N, N>& q,
                                               const Eigen::Matrix<double, M, M>& r);

// Finite-horizon DRE, discrete time (sampled data), closed form:
// P_{N-j} = P_ss + (A_cl^j)^T W (I + G_j W)^-1 A_cl^j,  G_j = D - A_cl^j D (A_cl^j)^T,  D - A_cl D A_cl^T = B
// S^-1 B^T, S = R + B^T P_ss B, W = F - P_ss: the exact solution of the Riccati difference equation with P_N
// = F.
template <int N, int M>
class DiscreteDre {
 public:
  using Mat = Eigen::Matrix<double, N, N>;

  static Solved<DiscreteDre> create(const Eigen::Matrix<double, N, N>& a,
                                    const Eigen::Matrix<double, N, M>& b,
                                    const Eigen::Matrix<double, N, N>& q,
                                    const Eigen::Matrix<double, M, M>& r,
                                    const Eigen::Matrix<double, N, N>& f);

  // P with `steps` samples to go (0 gives F).
  [[nodiscard]] Mat p(int steps) const;

  [[nodiscard]] const Mat& p_ss() const noexcept { return p_ss_; }
  [[nodiscard]] const Mat& a_cl() const noexcept { return a_cl_; }

 private:
  Mat p_ss_, a_cl_, d_, w_;
};

// Exact zero-order-hold discretisation: [ad bd; 0 I] = expm([a b; 0 0] dt).
template <int N, int M>
void zoh_discretise(const Eigen::Matrix<double, N, N>& a, const Eigen::Matrix<double, N, M>& b, double dt,
                    Eigen::Matrix<double, N, N>& ad, Eigen::Matrix<double, N, M>& bd);

// No definitions here (they are in control/src/riccati_impl.hpp), so no user compiles these templates again:
// riccati.cpp instantiates them for the firmware's sizes (design model N = 5, estimator N = 6, M = 1), the
// tests their own in tests/control/riccati_test_sizes.cpp.

}  // namespace rispa::control
