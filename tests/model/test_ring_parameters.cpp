#include <catch2/catch.hpp>

#include "rispa/model/ring_parameters.hpp"

using rispa::model::HcsParameters;
using rispa::model::kHcsPerRing;
using rispa::model::PlantRealism;
using rispa::model::RingParameters;

TEST_CASE("Ring defaults: kHcsPerRing HCS per ring with the model's table") {
  for (std::size_t rings : {1u, 2u, 3u}) {
    const RingParameters ring = RingParameters::defaults(rings);
    CHECK(ring.ring_count == rings);
    CHECK(ring.hcs_count() == rings * kHcsPerRing);
    for (const HcsParameters& hcs : ring.hcs) CHECK(hcs == HcsParameters{});
    CHECK_FALSE(validate(ring).has_value());
  }
}

TEST_CASE("Ring validation names the HCS and the member") {
  RingParameters ring = RingParameters::defaults(2);
  ring.hcs[7].damping_n_s_per_m = -1.0;
  auto error = validate(ring);
  REQUIRE(error.has_value());
  CHECK(error->hcs_index == 7u);
  CHECK(error->error.field == "damping_n_s_per_m");

  ring = RingParameters::defaults(1);
  ring.hcs[2].stroke_m = 0.03;  // past a0 = 26 mm
  error = validate(ring);
  REQUIRE(error.has_value());
  CHECK(error->error.field == "stroke_m");

  ring = RingParameters::defaults(1);
  ring.hcs.pop_back();
  error = validate(ring);
  REQUIRE(error.has_value());
  CHECK_FALSE(error->hcs_index.has_value());
  CHECK(error->error.field == "ring_count");
}

TEST_CASE("Plant realism validation names the member") {
  CHECK_FALSE(validate(PlantRealism{}).has_value());
  PlantRealism realism;
  realism.sensor.rest_distance_m = 0.0;
  REQUIRE(validate(realism).has_value());
  CHECK(validate(realism)->field == "sensor.rest_distance_m");
  realism = PlantRealism{};
  realism.dac_bits = 0;
  CHECK(validate(realism)->field == "dac_bits");
  realism = PlantRealism{};
  realism.integration_step_s = 0.05;
  CHECK(validate(realism)->field == "integration_step_s");
  realism = PlantRealism{};
  realism.regulator_time_constant_s = -0.01;
  CHECK(validate(realism)->field == "regulator_time_constant_s");
  // A denormal time constant makes 1/τ infinite (the plant turned NaN): rejected, 0 means no lag.
  realism.regulator_time_constant_s = 1e-320;
  REQUIRE(validate(realism).has_value());
  CHECK(validate(realism)->field == "regulator_time_constant_s");
  realism.regulator_time_constant_s = 1e-7;
  CHECK(validate(realism).has_value());
  realism.regulator_time_constant_s = 1e-6;
  CHECK_FALSE(validate(realism).has_value());
  realism.regulator_time_constant_s = 0.0;
  CHECK_FALSE(validate(realism).has_value());
}
