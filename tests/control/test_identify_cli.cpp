// rispa-design identify on a recorded identification run: the telemetry of five HCS excited one after
// the other (phases 1..5, program.type = "identify"), as `rispactl identify` records it.
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "../support/scratch_dir.hpp"
#include "../support/text_file.hpp"
#include "identification_rig.hpp"
#include "rispa/config/includes.hpp"

using rispa::testing::RigHcs;

using rispa::testing::read_file;

namespace {

std::filesystem::path temp_dir() {
  static const rispa::testing::ScratchDir dir("rispa-identify-cli");
  return dir.path();
}

// A telemetry file of `records` run one after the other (HCS i's in phase i + 1, the others at 0 kPa).
void write_telemetry(const std::filesystem::path& file,
                     const std::vector<rispa::control::IdentificationRecord>& records,
                     const std::string& config_file = "") {
  std::ofstream out(file);
  out << "# program.type = \"identify\"\n# telemetry.every = 1\n# model.hcs1.stiffness_n_per_m = 300\n";
  if (!config_file.empty()) out << "# config.file = \"" << config_file << "\"\n";
  out << "t,state";
  for (const char* column : {"meas", "cmd"})
    for (std::size_t i = 1; i <= records.size(); ++i) out << ',' << column << i;
  out << ",phase,marker\n";
  std::size_t row = 0;
  for (std::size_t h = 0; h < records.size(); ++h)
    for (std::size_t k = 0; k < records[h].command_kpa.size(); ++k, ++row) {
      out << static_cast<double>(row) * 0.02 << ",running";
      for (std::size_t i = 0; i < records.size(); ++i)
        out << ',' << (i == h ? records[h].position_mm[k] : 0.0);
      for (std::size_t i = 0; i < records.size(); ++i)
        out << ',' << (i == h ? records[h].command_kpa[k] : 0.0);
      out << ',' << h + 1 << ",\n";
    }
}

// Without `output`: the default file, beside the run's configuration.
int run_identify(const std::filesystem::path& telemetry, const std::filesystem::path& output,
                 std::string& out) {
  const auto log = temp_dir() / "identify.out";
  const std::string output_options =
      output.empty() ? "" : " --output '" + output.string() + "' --json '" + output.string() + ".json'";
  const std::string cmd = std::string("'") + RISPA_DESIGN_EXE + "' identify --telemetry '" +
                          telemetry.string() + "'" + output_options + " >'" + log.string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  out = read_file(log);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST_CASE("rispa-design identify writes the identified model of a recorded run, or nothing") {
  const std::vector<RigHcs> rig = rispa::testing::random_rig(21);
  std::vector<rispa::control::IdentificationRecord> records;
  for (std::size_t i = 0; i < rig.size(); ++i) records.push_back(rispa::testing::excite(rig, i, 100 + i));
  const auto telemetry = temp_dir() / "identify.csv";
  const auto output = temp_dir() / "identified_model.toml";

  SECTION("every HCS identified: the file holds their [[model.hcs]] tables") {
    write_telemetry(telemetry, records);
    std::string log;
    REQUIRE(run_identify(telemetry, output, log) == 0);
    CHECK(log.find("include = [\"identified_model.toml\"]") != std::string::npos);
    const std::string toml = read_file(output);
    INFO(toml);
    CHECK(toml.rfind("# AUTO-GENERATED", 0) == 0);
    CHECK(toml.find("mass_kg kept from the previous model") != std::string::npos);
    for (std::size_t i = 0; i < rig.size(); ++i) {
      const std::size_t table = toml.find("[[model.hcs]]\nindex = " + std::to_string(i + 1) + "\n");
      REQUIRE(table != std::string::npos);
      const std::size_t at = toml.find("stiffness_n_per_m = ", table);
      const double k = std::stod(toml.substr(at + 20));
      CHECK(std::abs(k / rig[i].hcs.stiffness_n_per_m - 1.0) < 0.03);
    }
    CHECK(read_file(output.string() + ".json").find("\"r_squared\"") != std::string::npos);
    // The Bode plots of the report (scripts/identification_bode.py, Debian's python3 and matplotlib).
    const std::string bode = std::string("/usr/bin/python3 '") + RISPA_SOURCE_DIR +
                             "/scripts/identification_bode.py' --report '" + output.string() +
                             ".json' --telemetry '" + telemetry.string() + "' --out-dir '" +
                             temp_dir().string() + "' >/dev/null";
    REQUIRE(std::system(bode.c_str()) == 0);
    for (std::size_t i = 1; i <= rig.size(); ++i)
      CHECK(std::filesystem::file_size(temp_dir() / ("bode_hcs" + std::to_string(i) + ".png")) > 10000);
    if (const char* keep = std::getenv("RISPA_KEEP_IDENTIFICATION"))  // for the README's figures
      std::filesystem::copy(
          temp_dir(), keep,
          std::filesystem::copy_options::overwrite_existing | std::filesystem::copy_options::recursive);
  }
  SECTION("without --output: written beside the run's configuration, which then includes it") {
    const auto config = temp_dir() / "rispa.toml";
    std::ofstream(config) << "# the rig's own configuration\n[loop]\nperiod_ms = 20.0\n";
    write_telemetry(telemetry, records, config.string());
    std::string log;
    REQUIRE(run_identify(telemetry, "", log) == 0);
    INFO(log);
    const std::string edited = read_file(config);
    CHECK(edited.find("include = [\"identified_model.toml\"]") != std::string::npos);
    CHECK(edited.find("# the rig's own configuration") != std::string::npos);
    const toml::table merged = rispa::config::parse_file_with_includes(config.string());
    const toml::array* hcs = merged["model"]["hcs"].as_array();
    REQUIRE(hcs != nullptr);
    CHECK(hcs->size() == rig.size());
    CHECK(merged["model"]["hcs"][0]["regulator_lag_s"].value<double>().has_value());
    REQUIRE(run_identify(telemetry, "", log) == 0);  // again: the include is there once
    const std::string again = read_file(config);
    CHECK(again.find("identified_model.toml") == again.rfind("identified_model.toml"));
  }

  SECTION("bad arguments and files are named, nothing is written") {
    write_telemetry(telemetry, records);
    std::filesystem::remove(output);
    const auto run = [&](const std::string& arguments) {
      const auto log = temp_dir() / "bad.out";
      const std::string cmd = std::string("'") + RISPA_DESIGN_EXE + "' identify " + arguments +
                              " --output '" + output.string() + "' >'" + log.string() + "' 2>&1";
      const int status = std::system(cmd.c_str());
      CHECK(WIFEXITED(status));
      CHECK(WEXITSTATUS(status) == 1);
      return read_file(log);
    };
    CHECK(run("--telemetry '" + telemetry.string() + "' --hcs 6").find("--hcs 6: expected all or 1..5") !=
          std::string::npos);
    CHECK(run("--telemetry '" + telemetry.string() + "' --hcs x").find("--hcs x") != std::string::npos);
    CHECK(run("--telemetry /nonexistent.csv").find("/nonexistent.csv: cannot open it") != std::string::npos);
    std::ofstream(telemetry, std::ios::app) << "1e9,running,zz\n";
    CHECK(run("--telemetry '" + telemetry.string() + "'").find("identify.csv:") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(output));
  }
  SECTION("one HCS's record cannot tell its lag: that HCS is named, nothing is written") {
    records[1] = rispa::testing::record_response(
        rig, 1, 7, 100.0, [](double t_s) { return 15.0 * (1.0 - std::cos(2.0 * M_PI * 0.02 * t_s)); });
    write_telemetry(telemetry, records);
    std::filesystem::remove(output);
    std::string log;
    CHECK(run_identify(telemetry, output, log) == 1);
    CHECK(log.find("HCS 2: not identifiable") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(output));
  }
}
