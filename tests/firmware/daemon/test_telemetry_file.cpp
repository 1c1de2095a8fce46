// The telemetry file on its own: the self-describing header (the parameters it states are the ones the
// configuration gives), decimation ([telemetry] every; the summary still counts every period), rotation
// (several files, each with the header, whose rows together are the run's, gap-free) and zstd compression
// (the zstd CLI decompresses it to the rows of an uncompressed run).

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "process.hpp"
#include "rispa/daemon/configuration.hpp"
#include "rispa/service/telemetry_output.hpp"
#include "sim_config.hpp"
#include "telemetry_csv.hpp"

namespace {

using rispa::testing::ScratchDir;
using rispa::testing::TelemetryCsv;

using rispa::testing::kSimConfig;
const std::string kProgram = R"({"type":"peristalsis","frequency_hz":0.5,"amplitude_mm":10})";

// config/sim.toml with `settings` added to its [telemetry] section, written into the scratch directory.
std::string sim_config_with(const ScratchDir& scratch, const std::string& settings) {
  std::string text = rispa::testing::read_file(kSimConfig);
  const std::size_t at = text.find("[telemetry]\n");
  REQUIRE(at != std::string::npos);
  text.insert(at + 12, settings + '\n');
  const std::string path = scratch.write("sim.toml", text);
  return path;
}

void run_rispad(const ScratchDir& scratch, const std::string& config, const std::string& csv,
                double duration_s) {
  std::string err;
  const int code = rispa::testing::run(
      {RISPAD_PATH, "--config", config, "--virtual-time", "--duration", std::to_string(duration_s),
       "--telemetry", csv, "--program", kProgram, "--socket", scratch.file("rispad.sock")},
      scratch.file("rispad"), nullptr, &err);
  INFO(err);
  REQUIRE(code == 0);
}

std::string command_output(const std::string& command) {
  std::string out;
  FILE* pipe = ::popen(command.c_str(), "r");
  REQUIRE(pipe != nullptr);
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0;) out.append(buffer, n);
  ::pclose(pipe);
  return out;
}

double header_number(const TelemetryCsv& csv, const std::string& key) {
  INFO(key);
  REQUIRE(csv.comments().count(key) == 1);
  return std::stod(csv.comments().at(key));
}

// The rows without the columns that time the machine (latency, execution time), which differ run to run.
std::vector<std::string> machine_free_rows(const TelemetryCsv& csv) {
  std::vector<std::string> rows;
  for (std::size_t row = 0; row < csv.size(); ++row) {
    std::string text;
    for (const char* column :
         {"t", "state", "ref1", "meas3", "est5", "true2", "cmd4", "p1", "phase", "program_t"}) {
      text += csv.text(row, column) + ',';
    }
    rows.push_back(text);
  }
  return rows;
}

}  // namespace

TEST_CASE(
    "telemetry header: firmware, configuration hash and the effective parameters the file was made with",
    "[daemon][telemetry][e2e]") {
  ScratchDir scratch;
  const std::string csv_path = scratch.file("t.csv");
  run_rispad(scratch, kSimConfig, csv_path, 2.0);
  const TelemetryCsv csv(csv_path);
  CHECK(csv.size() == 100);
  const auto& header = csv.comments();
  const auto sha256 = command_output("sha256sum '" + kSimConfig + "'").substr(0, 64);
  CHECK(header.at("config.sha256") == '"' + sha256 + '"');
  CHECK(header.at("firmware.version") == "\"0.1.0\"");
  const std::string commit = header.at("firmware.commit");
  CHECK((commit == "\"unknown\"" || commit.size() >= 42));
  CHECK(header.at("program.type") == "\"peristalsis\"");
  CHECK(header_number(csv, "program.frequency_hz") == 0.5);
  CHECK(header.count("file.sequence") == 0);  // rotation only

  const auto configuration = rispa::daemon::load_configuration(kSimConfig);
  REQUIRE(configuration.plant);
  for (std::size_t i = 0; i < configuration.hcs_count(); ++i) {
    const std::string hcs = "hcs" + std::to_string(i + 1) + ".";
    for (const auto& member : rispa::model::kHcsParameterMembers) {
      CHECK(header_number(csv, "model." + hcs + std::string(member.key)) ==
            configuration.model.hcs[i].*member.field);
      CHECK(header_number(csv, "plant." + hcs + std::string(member.key)) ==
            configuration.plant->parameters.hcs[i].*member.field);
    }
  }
  const auto& c = configuration.controller;
  CHECK(header_number(csv, "controller.q_r") == c.q_r);
  CHECK(header_number(csv, "controller.r") == c.r);
  CHECK(header_number(csv, "controller.f") == c.f);
  CHECK(header_number(csv, "controller.horizon_s") == c.horizon_s);
  CHECK(header_number(csv, "controller.kf_disturbance_walk_pa") == c.kf_disturbance_walk_pa);
  CHECK(header_number(csv, "controller.pressure_max_pa") == c.pressure_max_pa);
  CHECK(header_number(csv, "plant.regulator_time_constant_s") ==
        configuration.plant->realism.regulator_time_constant_s);
  CHECK(header_number(csv, "plant.sensor_noise_counts") == configuration.plant->realism.sensor_noise_counts);
  CHECK(header_number(csv, "plant.seed") == static_cast<double>(configuration.plant->realism.seed));
}

TEST_CASE("telemetry every = 5: a fifth of the rows, the summary still from every period",
          "[daemon][telemetry][e2e]") {
  ScratchDir scratch;
  run_rispad(scratch, kSimConfig, scratch.file("all.csv"), 5.0);
  const std::string config = sim_config_with(scratch, "every = 5");
  run_rispad(scratch, config, scratch.file("fifth.csv"), 5.0);
  const TelemetryCsv all(scratch.file("all.csv"));
  const TelemetryCsv fifth(scratch.file("fifth.csv"));
  REQUIRE(all.size() == 250);
  REQUIRE(fifth.size() == 50);
  for (std::size_t row = 0; row < fifth.size(); ++row) CHECK(fifth.text(row, "t") == all.text(5 * row, "t"));
  CHECK(fifth.comments().at("telemetry.every") == "5");
  const auto summary_all =
      nlohmann::json::parse(rispa::testing::read_file(scratch.file("all.csv.summary.json")));
  const auto summary_fifth =
      nlohmann::json::parse(rispa::testing::read_file(scratch.file("fifth.csv.summary.json")));
  CHECK(summary_fifth["run"]["records"] == 250);
  CHECK(summary_fifth["run"]["rmse_mm"].get<double>() ==
        Approx(summary_all["run"]["rmse_mm"].get<double>()).epsilon(1e-12));
  CHECK(summary_fifth["run"]["saturated_s"] == summary_all["run"]["saturated_s"]);
}

TEST_CASE("telemetry rotate_s = 1: several files with the header, their rows gap-free",
          "[daemon][telemetry][e2e]") {
  ScratchDir scratch;
  const std::string config = sim_config_with(scratch, "rotate_s = 1.0");
  const std::string first = scratch.file("rot.csv");
  run_rispad(scratch, config, first, 5.0);
  std::vector<double> t;
  for (uint64_t sequence = 1; sequence <= 5; ++sequence) {
    const std::string path = rispa::service::sequence_path(first, sequence);
    INFO(path);
    const TelemetryCsv csv(path);
    CHECK(csv.size() == 50);
    CHECK(csv.comments().at("file.sequence") == std::to_string(sequence));
    CHECK(csv.comments().count("config.sha256") == 1);
    for (std::size_t row = 0; row < csv.size(); ++row) t.push_back(csv.number(row, "t"));
  }
  CHECK(!std::ifstream(rispa::service::sequence_path(first, 6)));
  REQUIRE(t.size() == 250);
  for (std::size_t i = 1; i < t.size(); ++i) CHECK(t[i] - t[i - 1] == Approx(0.02).margin(1e-6));
}

TEST_CASE("telemetry compress = zstd: zstdcat gives the rows of an uncompressed run",
          "[daemon][telemetry][e2e]") {
  if (std::system("zstd --version >/dev/null 2>&1") != 0) {
    WARN("zstd CLI not installed: skipped");
    return;
  }
  ScratchDir scratch;
  run_rispad(scratch, kSimConfig, scratch.file("plain.csv"), 5.0);
  const std::string config = sim_config_with(scratch, "compress = \"zstd\"\nrotate_s = 2.0");
  run_rispad(scratch, config, scratch.file("packed.csv.zst"), 5.0);
  std::vector<std::string> rows;
  for (uint64_t sequence = 1; sequence <= 3; ++sequence) {
    const std::string packed = rispa::service::sequence_path(scratch.file("packed.csv.zst"), sequence);
    const std::string unpacked = scratch.file("unpacked" + std::to_string(sequence) + ".csv");
    REQUIRE(std::system(("zstd -q -d -c '" + packed + "' > '" + unpacked + "'").c_str()) == 0);
    const TelemetryCsv csv(unpacked);
    CHECK(csv.comments().at("file.sequence") == std::to_string(sequence));
    for (const std::string& row : machine_free_rows(csv)) rows.push_back(row);
  }
  CHECK(rows == machine_free_rows(TelemetryCsv(scratch.file("plain.csv"))));
}

TEST_CASE("telemetry compress = zstd to a full disk: records lost, exit 3, as uncompressed",
          "[daemon][telemetry][e2e]") {
  ScratchDir scratch;
  const std::string config = sim_config_with(scratch, "compress = \"zstd\"");
  std::string err;
  const int code = rispa::testing::run(
      {RISPAD_PATH, "--config", config, "--virtual-time", "--duration", "5", "--telemetry", "/dev/full",
       "--program", kProgram, "--socket", scratch.file("rispad.sock")},
      scratch.file("rispad"), nullptr, &err);
  INFO(err);
  CHECK(code == 3);
  CHECK(err.find(
            "is incomplete: 0 records written, 0 dropped (queue full), 250 lost to write errors, header not "
            "written (No space left on device)") != std::string::npos);
  CHECK(err.find("ended in state idle") != std::string::npos);
}
