// include = [...] in a rispad configuration: merged files, errors naming file, line and key (also for a key
// set in two files and a missing file), and add_include()'s text edit that keeps the user's comments.

#include <catch2/catch.hpp>

#include "random_rig.hpp"
#include "rispa/config/includes.hpp"
#include "rispa/config/section_reader.hpp"
#include "rispa/daemon/configuration.hpp"

using rispa::config::ConfigError;
using rispa::testing::read_file;
using rispa::testing::ScratchDir;
using rispa::testing::write_file;

namespace {

ConfigError load_error(const std::string& path) {
  try {
    (void)rispa::daemon::load_configuration(path);
  } catch (const ConfigError& error) {
    return error;
  }
  FAIL("the configuration was accepted");
  throw std::logic_error("unreachable");
}

}  // namespace

TEST_CASE("included calibration and model files are merged into the configuration", "[commissioning]") {
  ScratchDir scratch("rispa-include");
  const std::string config = rispa::testing::write_random_rig(scratch, 1);
  write_file(config, "include = [\"calibration.toml\", \"models/identified.toml\"]\n" +
                         read_file(config).substr(std::string("include = [\"calibration.toml\"]\n").size()));
  std::filesystem::create_directory(scratch.file("models"));
  write_file(
      scratch.file("models/identified.toml"),
      "[[model.hcs]]\nindex = 2\nmass_kg = 0.03\nstiffness_n_per_m = 310.0\ndamping_n_s_per_m = 140.0\n"
      "regulator_lag_s = 0.07\n");
  const auto configuration = rispa::daemon::load_configuration(config);
  CHECK(configuration.model.hcs[1].stiffness_n_per_m == 310.0);
  CHECK(configuration.model.hcs[1].regulator_lag_s == 0.07);
  CHECK(configuration.model.hcs[0].stiffness_n_per_m == rispa::model::HcsParameters{}.stiffness_n_per_m);
  REQUIRE(configuration.daemon.sensors.size() == 5);
  CHECK(configuration.daemon.sensors[4].calibration.size() == 54);  // -1.5 … 25 mm every 0.5 mm
  CHECK(configuration.daemon.sensors[4].bus_path == "/dev/i2c-1");  // the main file's wiring

  SECTION("a key in the included file keeps its file and line in errors") {
    write_file(scratch.file("models/identified.toml"), "\n[[model.hcs]]\nindex = 2\nmass_kg = -1.0\n");
    const auto error = load_error(config);
    CHECK(error.file() == scratch.file("models/identified.toml"));
    CHECK(error.line() == 4);
    CHECK(error.key() == "model.hcs[1].mass_kg");
  }
  SECTION("a broken calibration table in calibration.toml is named there") {
    std::string text = read_file(scratch.file("calibration.toml"));
    const auto at = text.find("calibration_counts = [") + std::string("calibration_counts = [").size();
    text.insert(at, "1, ");
    write_file(scratch.file("calibration.toml"), text);
    const auto error = load_error(config);
    CHECK(error.file() == scratch.file("calibration.toml"));
    CHECK(error.line() == 4);
    CHECK(error.key() == "sensor[1].calibration_counts");
  }
  SECTION("a key set in two files names both") {
    write_file(scratch.file("models/identified.toml"), "[plant]\nseed = 4\n");
    const auto error = load_error(config);
    CHECK(error.file() == scratch.file("models/identified.toml"));
    CHECK(error.line() == 2);
    CHECK(error.key() == "plant.seed");
    CHECK(error.message().find("also set in " + config + ":") != std::string::npos);
  }
  SECTION("a table both in the main file and the calibration names both") {
    std::string text = read_file(config);
    text.replace(text.find("mux_channel = 0\n"), 16, "mux_channel = 0\ncalibration_mm = [0, 25]\n");
    write_file(config, text);
    const auto error = load_error(config);
    CHECK(error.file() == scratch.file("calibration.toml"));
    CHECK(error.key() == "sensor[1].calibration_mm");
    CHECK(error.message().find(config) != std::string::npos);
  }
  SECTION("a missing included file is named") {
    std::filesystem::remove(scratch.file("models/identified.toml"));
    const auto error = load_error(config);
    CHECK(error.file() == config);
    CHECK(error.line() == 1);
    CHECK(error.key() == "include");
    CHECK(error.message().find("identified.toml' does not exist") != std::string::npos);
  }
  SECTION("an included file may not include further, nor be given twice") {
    write_file(scratch.file("models/identified.toml"), "include = [\"../calibration.toml\"]\n");
    CHECK(load_error(config).message() == "an included file may not include others");
    write_file(config, "include = [\"calibration.toml\", \"./calibration.toml\"]\n" +
                           read_file(config).substr(read_file(config).find('\n') + 1));
    CHECK(load_error(config).key() == "include");
  }
}

TEST_CASE("add_include edits the configuration's text and keeps its comments", "[commissioning]") {
  ScratchDir scratch("rispa-add-include");
  const std::string path = scratch.file("rig.toml");
  const std::string original =
      "# my rig: comments stay\n\n[loop]  # the loop\nperiod_ms = 20.0\n\n[[sensor]]\nbus = 1\n";
  write_file(path, original);
  CHECK(rispa::config::add_include(path, "calibration.toml"));
  CHECK(read_file(path) ==
        "# my rig: comments stay\n\ninclude = [\"calibration.toml\"]\n\n[loop]  # the loop\n"
        "period_ms = 20.0\n\n[[sensor]]\nbus = 1\n");
  CHECK_FALSE(rispa::config::add_include(path, "calibration.toml"));  // already there
  CHECK(rispa::config::add_include(path, "identified_model.toml"));
  CHECK(read_file(path).find("include = [\"calibration.toml\", \"identified_model.toml\"]\n") !=
        std::string::npos);

  write_file(path, "include = [  # tools' files\n  \"a.toml\",\n]\n[loop]\n");
  CHECK(rispa::config::add_include(path, "b.toml"));
  CHECK(read_file(path) == "include = [  # tools' files\n  \"a.toml\", \"b.toml\"\n]\n[loop]\n");
  write_file(path, "include = []\n");
  CHECK(rispa::config::add_include(path, "b.toml"));
  CHECK(read_file(path) == "include = [\"b.toml\"]\n");

  write_file(path, "include = \"a.toml\"\n");
  CHECK_THROWS_AS(rispa::config::add_include(path, "b.toml"), ConfigError);
}

TEST_CASE("remove_array_table_keys moves a sensor's own tables out of the main file", "[commissioning]") {
  ScratchDir scratch("rispa-remove-keys");
  const std::string path = scratch.file("rig.toml");
  write_file(path,
             "[[sensor]]  # HCS 1\nbus = 1\n# measured 2025\ncalibration_mm = [0, 1,\n  2]\n"
             "calibration_counts = [3, 2, 1]\nled_current_ma = 50\n[[sensor]]\nbus = 1\n");
  CHECK(rispa::config::remove_array_table_keys(path, "sensor", {"calibration_mm", "calibration_counts"},
                                               "calibration.toml") == 2);
  CHECK(read_file(path) ==
        "[[sensor]]  # HCS 1\nbus = 1\n# measured 2025\n# calibration_mm, calibration_counts: in "
        "calibration.toml "
        "(auto-generated)\nled_current_ma = 50\n[[sensor]]\nbus = 1\n");
}
