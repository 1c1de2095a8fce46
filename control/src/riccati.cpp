// The discrete-time Riccati numerics of riccati.hpp, compiled once for the sizes the firmware and its tests use.
#include "rispa/control/riccati.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "riccati_detail.hpp"

namespace rispa::control {

template <int N>
Eigen::Matrix<double, N, N> expm(const Eigen::Matrix<double, N, N>& a_in) {
  using Mat = Eigen::Matrix<double, N, N>;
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

template <int N>
Solved<Eigen::Matrix<double, N, N>> solve_stein(const Eigen::Matrix<double, N, N>& a,
                                                const Eigen::Matrix<double, N, N>& c) {
  using Mat = Eigen::Matrix<double, N, N>;
  using Big = detail::KroneckerMatrix<N>;
  if (!a.allFinite() || !c.allFinite()) return {Mat{}, RiccatiStatus::non_finite};
  const Eigen::Index n = a.rows();
  Big k = Big::Identity(n * n, n * n);  // I - A kron A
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
    if (k & 1) phi = (phi * base).eval();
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

// The sizes used: see riccati.hpp. zoh_discretise<N, 1> instantiates expm<N + 1>.
template Eigen::Matrix2d expm<2>(const Eigen::Matrix2d&);
template Eigen::MatrixXd expm<Eigen::Dynamic>(const Eigen::MatrixXd&);
template Solved<Eigen::Matrix4d> solve_stein<4>(const Eigen::Matrix4d&, const Eigen::Matrix4d&);
template Solved<Eigen::Matrix4d> solve_dare<4, 1>(const Eigen::Matrix4d&, const Eigen::Vector4d&,
                                                  const Eigen::Matrix4d&, const Eigen::Matrix<double, 1, 1>&);
template class DiscreteDre<5, 1>;
template Solved<Eigen::Matrix<double, 5, 5>> solve_dare<5, 1>(const Eigen::Matrix<double, 5, 5>&,
                                                              const Eigen::Matrix<double, 5, 1>&,
                                                              const Eigen::Matrix<double, 5, 5>&,
                                                              const Eigen::Matrix<double, 1, 1>&);
template void zoh_discretise<4, 1>(const Eigen::Matrix4d&, const Eigen::Vector4d&, double, Eigen::Matrix4d&,
                                   Eigen::Vector4d&);
template void zoh_discretise<5, 1>(const Eigen::Matrix<double, 5, 5>&, const Eigen::Matrix<double, 5, 1>&, double,
                                   Eigen::Matrix<double, 5, 5>&, Eigen::Matrix<double, 5, 1>&);
template void zoh_discretise<6, 1>(const Eigen::Matrix<double, 6, 6>&, const Eigen::Matrix<double, 6, 1>&, double,
                                   Eigen::Matrix<double, 6, 6>&, Eigen::Matrix<double, 6, 1>&);

}  // namespace rispa::control
