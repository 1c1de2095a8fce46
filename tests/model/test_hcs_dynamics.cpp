#include <catch2/catch.hpp>
#include <random>

#include "rispa/model/hcs_dynamics.hpp"

using rispa::model::HcsDynamics;
using rispa::model::HcsParameters;
using rispa::model::HcsState;

TEST_CASE("SDC form reproduces the input-affine dynamics: A(x)x + B(x)u = f(x) + g(x)u") {
  const HcsDynamics model{HcsParameters{}};
  std::mt19937_64 rng(20211067);
  std::uniform_real_distribution<double> r(-0.005, 0.022);
  std::uniform_real_distribution<double> v(-0.2, 0.2);
  std::uniform_real_distribution<double> angle(-0.2, 0.2);
  std::uniform_real_distribution<double> rate(-5.0, 5.0);
  std::uniform_real_distribution<double> pressure(0.0, 50e3);
  for (int i = 0; i < 10000; ++i) {
    HcsState x;
    x << r(rng), v(rng), angle(rng), rate(rng);
    const double u = pressure(rng);
    const HcsState sdc = model.sdc_a(x) * x + model.sdc_b(x) * u;
    const HcsState exact = model.drift(x) + model.input_gain(x) * u;
    const double scale = std::max(exact.norm(), 1e-300);
    REQUIRE((sdc - exact).norm() / scale < 1e-12);
  }
}

TEST_CASE("Default parameters validate and give the documented input gain") {
  const HcsParameters defaults{};
  CHECK_FALSE(rispa::model::validate(defaults).has_value());
  const HcsDynamics model{defaults};
  // B(0) in mm/s^2 per kPa is 4800 (model.md §2).
  CHECK(model.input_gain(HcsState::Zero())(1) * 1e3 /* m to mm */ * 1e3 /* per Pa to per kPa */ ==
        Approx(4800.0));
}

TEST_CASE("Parameter validation names the offending field") {
  HcsParameters p;
  p.inner_radius_m = 0.05;
  const auto error = rispa::model::validate(p);
  REQUIRE(error.has_value());
  CHECK(error->field == "inner_radius_m");
}
