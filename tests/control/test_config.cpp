#include <catch2/catch.hpp>

#include "rispa/config/section_reader.hpp"
#include "rispa/control/controller_config.hpp"

using namespace rispa;

TEST_CASE("load_controller_config reads keys, keeps defaults, and names file, line and key on errors") {
  const auto table =
      config::parse_string("[control]\nmode = \"sdre\"\nq_r = 2.0\nhorizon_s = 4\n", "test.toml");
  config::SectionReader root(table, "test.toml", "");
  auto section = root.table("control");
  const control::ControllerConfig c = control::load_controller_config(section);
  CHECK(c.mode == control::ControlMode::sdre);
  CHECK(c.q_r == 2.0);
  CHECK(c.horizon_s == 4.0);
  CHECK(c.r == control::ControllerConfig{}.r);

  const auto unknown = config::parse_string("[control]\nq_r = 1.0\nqr = 2.0\n", "bad.toml");
  config::SectionReader root2(unknown, "bad.toml", "");
  auto s2 = root2.table("control");
  try {
    (void)control::load_controller_config(s2);
    FAIL("unknown key accepted");
  } catch (const config::ConfigError& e) {
    CHECK(e.key() == "control.qr");
    CHECK(e.line() == 3);
  }
  const auto range = config::parse_string("[control]\nr = -1\n", "range.toml");
  config::SectionReader root3(range, "range.toml", "");
  auto s3 = root3.table("control");
  CHECK_THROWS_AS(control::load_controller_config(s3), config::ConfigError);
  const auto mode = config::parse_string("[control]\nmode = \"lqr\"\n", "mode.toml");
  config::SectionReader root4(mode, "mode.toml", "");
  auto s4 = root4.table("control");
  CHECK_THROWS_WITH(control::load_controller_config(s4), Catch::Contains("control.mode"));
}

TEST_CASE("validate(ControllerConfig) names the problem") {
  control::ControllerConfig c;
  CHECK_FALSE(control::validate(c).has_value());
  c.grid_points = 1;
  REQUIRE(control::validate(c).has_value());
  CHECK(control::validate(c)->find("grid_points") != std::string::npos);
}
