#pragma once
// Continuous-time Riccati numerics for small systems (n <= 8, m <= 4: rispa-design's `riccati` command), on
// dynamic matrices. A library of their own (rispa::continuous_riccati): the firmware's controller is
// sampled-data and uses riccati.hpp only.
//
//  * solve_lyapunov       A X + X A^T = C                (continuous Lyapunov)
//  * solve_care           stabilising solution of P A + A^T P - P B R^-1 B^T P + Q = 0
//  * ContinuousDre        the finite-horizon DRE  -P' = PA + A^T P - PEP + Q, P(t_f) = F, in the closed form
//                         P(tau) = P_ss + Phi^T W (I + G W)^-1 Phi (only decaying exponentials; F - P_ss
//                         never inverted; valid for F = 0, F = P_ss and rank-deficient F)
//
// As in riccati.hpp, inputs are validated and residuals checked; failures come back as a RiccatiStatus.

#include <Eigen/Core>

#include "rispa/control/riccati.hpp"

namespace rispa::control {

// A X + X A^T = C (Kronecker form: small n only).
Solved<Eigen::MatrixXd> solve_lyapunov(const Eigen::MatrixXd& a, const Eigen::MatrixXd& c);

struct CareSolution {
  Eigen::MatrixXd p;     // stabilising solution
  Eigen::MatrixXd a_cl;  // A - E P
  Eigen::MatrixXd e;     // B R^-1 B^T
};

// Matrix sign function of the Hamiltonian (determinant-scaled Newton iteration), the stable invariant
// subspace, then Newton-Kleinman refinement steps (each a Lyapunov solve) and a residual and closed-loop
// check.
Solved<CareSolution> solve_care(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const Eigen::MatrixXd& q,
                                const Eigen::MatrixXd& r);

class ContinuousDre {
 public:
  static Solved<ContinuousDre> create(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                      const Eigen::MatrixXd& q, const Eigen::MatrixXd& r,
                                      const Eigen::MatrixXd& f);

  // P at time-to-go tau >= 0 (tau < 0 is the caller's error; it is clamped to 0 here).
  [[nodiscard]] Eigen::MatrixXd p(double tau) const;

  [[nodiscard]] const Eigen::MatrixXd& p_ss() const noexcept { return p_ss_; }
  [[nodiscard]] const Eigen::MatrixXd& a_cl() const noexcept { return a_cl_; }

 private:
  Eigen::MatrixXd p_ss_, a_cl_, d_, w_;
};

}  // namespace rispa::control
