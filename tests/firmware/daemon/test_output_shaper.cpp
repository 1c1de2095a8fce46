#include <array>
#include <catch2/catch.hpp>
#include <limits>

#include "rispa/daemon/output_shaper.hpp"

using rispa::daemon::OutputShaper;

TEST_CASE("output shaper: rate limit then saturation", "[daemon][shaper]") {
  OutputShaper shaper({50.0, 20.0}, 1000.0);  // 20 kPa per 20 ms period
  std::array<double, 2> u{45.0, 45.0};
  shaper.shape(u, 0.02);
  CHECK(u[0] == Approx(20.0));
  CHECK(u[1] == Approx(20.0));
  u = {45.0, 45.0};
  shaper.shape(u, 0.02);
  CHECK(u[0] == Approx(40.0));
  CHECK(u[1] == Approx(20.0));  // saturated at its own p_max
  u = {-10.0, std::numeric_limits<double>::quiet_NaN()};
  shaper.shape(u, 0.02);
  CHECK(u[0] == Approx(20.0));  // falls at the rate limit
  CHECK(u[1] == Approx(0.0));   // NaN vents, and 20 → 0 is within one step
  shaper.vent(u);
  CHECK(u[0] == 0.0);
  u = {50.0, 0.0};
  shaper.shape(u, 0.02);
  CHECK(u[0] == Approx(20.0));  // the ramp restarts from the vented output
}
