#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "rispa/daemon/envelope_guard.hpp"

using rispa::daemon::EnvelopeGuard;
using rispa::daemon::EnvelopeLimits;
using rispa::daemon::Fault;

TEST_CASE("envelope guard trips after the persistence window and latches", "[daemon][guard]") {
  EnvelopeGuard guard(EnvelopeLimits{55.0, -3.0, 23.0, 3}, 2);
  std::array<double, 2> p{10.0, 60.0};
  std::array<double, 2> r{5.0, 5.0};
  CHECK_FALSE(guard.check(p, r));
  CHECK_FALSE(guard.check(p, r));
  CHECK(guard.check(p, r));
  CHECK(guard.trip().cause == Fault::envelope_pressure);
  CHECK(guard.trip().channel == 1);
  CHECK(guard.trip().value == 60.0);
  p[1] = 0.0;
  CHECK(guard.check(p, r));  // latched
  guard.reset();
  CHECK_FALSE(guard.check(p, r));
}

TEST_CASE("envelope guard: a transient excursion shorter than the window does not trip", "[daemon][guard]") {
  EnvelopeGuard guard(EnvelopeLimits{55.0, -3.0, 23.0, 3}, 1);
  std::array<double, 1> p{0.0};
  std::array<double, 1> r{30.0};
  CHECK_FALSE(guard.check(p, r));
  CHECK_FALSE(guard.check(p, r));
  r[0] = 10.0;
  CHECK_FALSE(guard.check(p, r));
  r[0] = -5.0;
  CHECK_FALSE(guard.check(p, r));
  CHECK_FALSE(guard.check(p, r));
  CHECK(guard.check(p, r));
  CHECK(guard.trip().cause == Fault::envelope_stroke);
}

TEST_CASE("envelope guard treats NaN as outside", "[daemon][guard]") {
  EnvelopeGuard guard(EnvelopeLimits{55.0, -3.0, 23.0, 1}, 1);
  std::array<double, 1> p{0.0};
  std::array<double, 1> r{std::numeric_limits<double>::quiet_NaN()};
  CHECK(guard.check(p, r));
  CHECK(guard.trip().cause == Fault::envelope_stroke);
}
