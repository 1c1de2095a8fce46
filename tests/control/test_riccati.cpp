// Riccati numerics: expm, Lyapunov/Stein, CARE/DARE (stiff HCS system, uncontrollable mode, invalid
// problems), and the finite-horizon closed forms against independent numerical solutions.
#include <Eigen/Eigenvalues>
#include <catch2/catch.hpp>
#include <cmath>
#include <iostream>

#include "rispa/control/continuous_riccati.hpp"
#include "rispa/control/program_plan.hpp"
#include "rispa/control/riccati.hpp"
#include "rispa/model/hcs_dynamics.hpp"

using namespace rispa::control;
using M4 = Eigen::Matrix4d;
using V4 = Eigen::Matrix<double, 4, 1>;
using R1 = Eigen::Matrix<double, 1, 1>;

namespace {

// The HCS model at r in controller units (mm, mm/s, rad, rad/s, kPa), 4 states: B(0) = [0, 4800, 0, 2.04].
void hcs_system(double r_m, double lever_arm_m, M4& a, V4& b) {
  rispa::model::HcsParameters p;
  p.lever_arm_m = lever_arm_m;
  const DesignModel m = design_model(p, r_m, 0.0);
  a = m.a.topLeftCorner<4, 4>();
  b = m.a.block<4, 1>(0, 4);
}

M4 default_q() { return V4(1.0, 1e-6, 1e-3, 1e-3).asDiagonal(); }
R1 default_r() { return R1::Constant(0.02); }

double rel(const Eigen::MatrixXd& x, const Eigen::MatrixXd& ref) { return (x - ref).norm() / ref.norm(); }

// Independent reference: classical RK4 on dP/dtau = PA + A^T P - P E P + Q, with steps small enough for the
// stiff closed loop (eigenvalues of the DRE's linearisation near -12000 1/s): 1 us up to 20 ms, then 10 us.
struct Rk4Dre {
  M4 a, e, q;
  M4 rhs(const M4& p) const { return p * a + a.transpose() * p - p * e * p + q; }
  M4 integrate(M4 p, double from, double to) const {
    double t = from;
    while (t < to - 1e-15) {
      const double h = std::min(t < 0.02 ? 1e-6 : 1e-5, to - t);
      const M4 k1 = rhs(p), k2 = rhs(p + 0.5 * h * k1), k3 = rhs(p + 0.5 * h * k2), k4 = rhs(p + h * k3);
      p += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      t += h;
    }
    return p;
  }
};

}  // namespace

TEST_CASE("expm matches a closed-form exponential, including a stiff matrix") {
  Eigen::Matrix2d a;
  a << -6000.0, 1.0, 0.0, -2.0;  // e^{At} = [[e1, (e2 - e1)/(l1 - l2)... ]]
  const double t = 0.7;
  const Eigen::Matrix2d e = expm(Eigen::Matrix2d(a * t));
  const double e1 = std::exp(-6000.0 * t), e2 = std::exp(-2.0 * t);
  CHECK(e(0, 0) == Approx(e1).margin(1e-300));
  CHECK(e(1, 1) == Approx(e2).epsilon(1e-11));  // 10 squarings at norm 4200 cost ~3 digits
  CHECK(e(0, 1) == Approx((e2 - e1) / (-2.0 + 6000.0)).epsilon(1e-12));
  CHECK(e(1, 0) == 0.0);
  Eigen::Matrix2d rot;
  rot << 0.0, -1.0, 1.0, 0.0;
  const Eigen::Matrix2d r = expm(Eigen::Matrix2d(rot * 1.3));
  CHECK(r(0, 0) == Approx(std::cos(1.3)).epsilon(1e-14));
  CHECK(r(1, 0) == Approx(std::sin(1.3)).epsilon(1e-14));
}

TEST_CASE("Lyapunov and Stein solutions have small residuals; a singular equation is an error") {
  M4 a;
  V4 b;
  hcs_system(0.01, 0.5e-3, a, b);
  const M4 c = b * b.transpose();
  const auto x = solve_lyapunov(a, c);
  REQUIRE(x.ok());
  CHECK(x.residual < 1e-12);
  CHECK((a * x.value + x.value * a.transpose() - c).norm() / c.norm() < 1e-10);
  M4 ad;
  V4 bd;
  zoh_discretise<4, 1>(a, b, 0.02, ad, bd);
  const auto s = solve_stein<4>(ad, M4(bd * bd.transpose()));
  REQUIRE(s.ok());
  CHECK(s.residual < 1e-12);
  Eigen::Matrix2d sing;
  sing << 0.0, 1.0, 0.0, -1.0;  // eigenvalue 0: lambda_i + lambda_j = 0
  CHECK(solve_lyapunov(sing, Eigen::Matrix2d::Identity()).status == RiccatiStatus::singular_equation);
}

TEST_CASE("CARE: stabilising solution of the stiff HCS system, with and without the lateral input (e = 0)") {
  for (double lever : {0.5e-3, 0.0}) {
    M4 a;
    V4 b;
    hcs_system(0.0, lever, a, b);
    Eigen::EigenSolver<Eigen::MatrixXd> open(a);
    INFO("open-loop eigenvalues " << open.eigenvalues().transpose());
    CHECK(open.eigenvalues().real().minCoeff() < -5000.0);  // the stiff mode
    const auto care = solve_care(a, b, default_q(), default_r());
    REQUIRE(care.ok());
    CHECK(care.residual < 1e-12);
    Eigen::EigenSolver<Eigen::MatrixXd> closed(care.value.a_cl);
    CHECK(closed.eigenvalues().real().maxCoeff() < 0.0);
    // P is symmetric positive semidefinite.
    CHECK((care.value.p - care.value.p.transpose()).norm() < 1e-12 * care.value.p.norm());
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> pe(care.value.p);
    CHECK(pe.eigenvalues().minCoeff() > -1e-12 * pe.eigenvalues().maxCoeff());
    // Same solution by the DARE of a very fine discretisation? No: check against the Newton fixed point
    // instead.
    const M4 res = care.value.p * a + a.transpose() * care.value.p -
                   care.value.p * care.value.e * care.value.p + default_q();
    CHECK(res.norm() < 1e-9 * care.value.p.norm());
  }
}

TEST_CASE("CARE/DARE: invalid problems are errors, never NaN") {
  M4 a;
  V4 b;
  hcs_system(0.0, 0.5e-3, a, b);
  const M4 q = default_q();
  const R1 r = default_r();
  SECTION("not stabilisable: an unstable mode the input cannot reach") {
    M4 a2 = a;
    a2(2, 2) = 0.0;
    a2(3, 2) = 5.0;  // theta subsystem unstable (positive stiffness feedback)...
    a2(3, 1) = 0.0;
    a2(1, 3) = 0.0;
    V4 b2 = b;
    b2(3) = 0.0;  // ...and not actuated (e = 0)
    CHECK(solve_care(a2, b2, q, r).status == RiccatiStatus::not_stabilisable);
    M4 ad;
    V4 bd;
    zoh_discretise<4, 1>(a2, b2, 0.02, ad, bd);
    CHECK(solve_dare<4, 1>(ad, bd, q, r).status == RiccatiStatus::not_stabilisable);
  }
  SECTION("Q not symmetric / indefinite, R not positive definite, NaN") {
    M4 qa = q;
    qa(0, 1) = 0.5;
    CHECK(solve_care(a, b, qa, r).status == RiccatiStatus::q_not_symmetric);
    M4 qn = q;
    qn(0, 0) = -1.0;
    CHECK(solve_care(a, b, qn, r).status == RiccatiStatus::q_not_psd);
    CHECK(solve_care(a, b, q, R1::Constant(0.0)).status == RiccatiStatus::r_not_pd);
    CHECK(solve_care(a, b, q, R1::Constant(-1.0)).status == RiccatiStatus::r_not_pd);
    M4 an = a;
    an(1, 1) = std::nan("");
    CHECK(solve_care(an, b, q, r).status == RiccatiStatus::non_finite);
  }
  SECTION("F indefinite") {
    M4 f = M4::Zero();
    f(0, 0) = -1.0;
    CHECK(ContinuousDre::create(a, b, q, r, f).status == RiccatiStatus::f_not_psd);
  }
  SECTION("an unobservable mode on the imaginary axis: no stabilising solution") {
    Eigen::Matrix2d a2;
    a2 << 0.0, 1.0, -1.0, 0.0;  // undamped oscillator
    Eigen::Matrix<double, 2, 1> b2(0.0, 1.0);
    const auto s = solve_care(a2, b2, Eigen::Matrix2d::Zero(), R1::Constant(1.0));
    CHECK_FALSE(s.ok());
    CHECK(s.status == RiccatiStatus::no_stabilising_solution);
  }
}

TEST_CASE(
    "FH DRE closed form agrees with an independent RK4 backward integration to 1e-9 (stiff HCS, tau 0..10 "
    "s)") {
  M4 a;
  V4 b;
  hcs_system(0.0, 0.5e-3, a, b);
  const M4 q = default_q();
  const R1 r = default_r();
  const auto care = solve_care(a, b, q, r);
  REQUIRE(care.ok());
  Eigen::EigenSolver<Eigen::MatrixXd> closed(care.value.a_cl);
  INFO("A_cl eigenvalues " << closed.eigenvalues().transpose());
  CHECK(closed.eigenvalues().real().minCoeff() < -5000.0);  // still stiff in closed loop
  M4 rank_deficient = M4::Zero();
  rank_deficient(0, 0) = 1000.0;  // f on r only: rank 1
  const std::pair<const char*, M4> cases[] = {
      {"F = 0", M4::Zero()}, {"F = P_ss", care.value.p}, {"F rank 1", rank_deficient}};
  const Rk4Dre rk4{a, care.value.e, q};
  const double taus[] = {0.0, 1e-4, 1e-3, 5e-3, 0.02, 0.1, 0.3, 1.0, 2.0, 3.0, 5.0, 10.0};
  for (const auto& [name, f] : cases) {
    const auto dre = ContinuousDre::create(a, b, q, r, f);
    REQUIRE(dre.ok());
    M4 p_num = f;
    double t = 0.0;
    double worst = 0.0;
    for (double tau : taus) {
      p_num = rk4.integrate(p_num, t, tau);
      t = tau;
      const M4 p_cf = dre.value.p(tau);
      REQUIRE(p_cf.allFinite());
      const double e = tau == 0.0 ? (p_cf - f).norm() / std::max(1.0, f.norm()) : rel(p_cf, p_num);
      worst = std::max(worst, e);
      INFO(name << " tau " << tau << " relative difference " << e);
      CHECK(e < 1e-9);
    }
    std::cout << "[riccati] closed form vs RK4, " << name << ": worst relative difference " << worst << "\n";
  }
}

TEST_CASE("Discrete FH closed form equals the Riccati difference recursion; DARE residual") {
  const DesignModel m = design_model(rispa::model::HcsParameters{}, 0.01, 0.0);
  Eigen::Matrix<double, 5, 5> ad;
  Eigen::Matrix<double, 5, 1> bd;
  zoh_discretise<5, 1>(m.a, m.b, 0.02, ad, bd);
  Eigen::Matrix<double, 5, 1> qd(1.0, 1e-6, 1e-3, 1e-3, 0.0);
  const Eigen::Matrix<double, 5, 5> q = qd.asDiagonal();
  Eigen::Matrix<double, 5, 5> f = Eigen::Matrix<double, 5, 5>::Zero();
  f(0, 0) = 100.0;
  const auto dre = DiscreteDre<5, 1>::create(ad, bd, q, default_r(), f);
  REQUIRE(dre.ok());
  CHECK(dre.residual < 1e-10);
  Eigen::Matrix<double, 5, 5> p = f;
  double worst = 0.0;
  for (int j = 0; j <= 500; ++j) {
    const Eigen::Matrix<double, 5, 5> cf = dre.value.p(j);
    worst = std::max(worst, (cf - p).norm() / std::max(1.0, p.norm()));
    const double s = 0.02 + bd.dot(p * bd);
    const Eigen::Matrix<double, 1, 5> k = bd.transpose() * p * ad / s;
    p = (q + ad.transpose() * p * (ad - bd * k)).eval();
    p = (0.5 * (p + p.transpose())).eval();
  }
  std::cout << "[riccati] discrete closed form vs recursion, 500 steps: worst relative difference " << worst
            << "\n";
  CHECK(worst < 1e-9);
  CHECK((dre.value.p(100000) - dre.value.p_ss()).norm() < 1e-9 * dre.value.p_ss().norm());
}
