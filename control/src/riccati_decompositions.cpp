// The decompositions riccati_impl.hpp declares (Kronecker-form solve, symmetric and general eigenvalues, the
// PBH test), in dynamic size: compiled once here, for every size riccati.cpp and the tests instantiate.
#include <Eigen/Eigenvalues>
#include <complex>

#include "riccati_impl.hpp"

namespace rispa::control::detail {

Solved<Eigen::MatrixXd> solve_kronecker_system(const Eigen::MatrixXd& k, const Eigen::MatrixXd& c) {
  Solved<Eigen::MatrixXd> out;
  const Eigen::Index n = c.rows();
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(k);
  if (!lu.isInvertible()) {
    out.status = RiccatiStatus::singular_equation;
    return out;
  }
  const Eigen::VectorXd x = lu.solve(Eigen::Map<const Eigen::VectorXd>(c.data(), n * n));
  out.value = Eigen::Map<const Eigen::MatrixXd>(x.data(), n, n);
  if (!out.value.allFinite()) out.status = RiccatiStatus::singular_equation;
  return out;
}

void symmetric_extremes(const Eigen::MatrixXd& m, double& min_eig, double& max_abs) {
  if (m.rows() == 0) {
    min_eig = 0.0;
    max_abs = 0.0;
    return;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(m, Eigen::EigenvaluesOnly);
  min_eig = es.eigenvalues().minCoeff();
  max_abs = es.eigenvalues().cwiseAbs().maxCoeff();
}

double spectral_radius(const Eigen::MatrixXd& m) {
  const Eigen::EigenSolver<Eigen::MatrixXd> es(m, false);
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

bool stabilisable(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, bool discrete) {
  using CMat = Eigen::MatrixXcd;
  const Eigen::Index n = a.rows();
  const Eigen::ComplexEigenSolver<CMat> es(CMat(a.cast<std::complex<double>>()), false);
  if (es.info() != Eigen::Success) return false;
  const double scale = std::max(1e-300, a.norm() + b.norm());
  const CMat bbt = (b * b.transpose()).cast<std::complex<double>>();
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::complex<double> lambda = es.eigenvalues()(i);
    const bool unstable = discrete ? std::abs(lambda) >= 1.0 - 1e-12 : lambda.real() >= -1e-12 * scale;
    if (!unstable) continue;
    const CMat shifted = a.cast<std::complex<double>>() - lambda * CMat::Identity(n, n);
    const CMat gram = shifted * shifted.adjoint() + bbt;
    const Eigen::SelfAdjointEigenSolver<CMat> gs(gram, Eigen::EigenvaluesOnly);
    const double sigma_min = std::sqrt(std::max(0.0, gs.eigenvalues().minCoeff()));
    if (sigma_min <= 1e-9 * scale) return false;
  }
  return true;
}

}  // namespace rispa::control::detail
