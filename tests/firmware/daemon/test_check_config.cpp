// rispad --check-config on the shipped configurations and on broken ones: every broken file makes
// it exit 2 with a message naming the file, the line and the key.

#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <fstream>
#include <string>
#include <utility>

#include "process.hpp"

namespace {

const std::string kConfigs = std::string(RISPA_SOURCE_DIR) + "/tests/firmware/daemon/configs/";

// 1-based line of the first line containing `marker`.
int line_of(const std::string& path, const std::string& marker) {
  std::ifstream in(path);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.find(marker) != std::string::npos) return number;
  }
  FAIL("marker '" << marker << "' not in " << path);
  return 0;
}

struct Broken {
  const char* file;
  const char* key;     // expected in "key '<key>'" ("" for a syntax error)
  const char* marker;  // text on the line the message must name ("" : line 1, the file's root)
  const char* why;     // a word of the message
};

}  // namespace

TEST_CASE("check-config accepts the shipped configurations", "[daemon][config][e2e]") {
  rispa::testing::ScratchDir scratch;
  for (const char* name : {"config/sim.toml", "config/rispa.toml", "config/fh_vs_sdre.toml"}) {
    std::string out;
    std::string err;
    const std::string path = std::string(RISPA_SOURCE_DIR) + "/" + name;
    const int code =
        rispa::testing::run({RISPAD_PATH, "--check-config", path}, scratch.file("ok"), &out, &err);
    INFO(name << ": " << err);
    CHECK(code == 0);
    CHECK(out.find(": ok") != std::string::npos);
  }
}

TEST_CASE("check-config rejects broken configurations with file, line and key", "[daemon][config][e2e]") {
  static const Broken kBroken[] = {
      {"01_syntax_error.toml", "", "2500.0 kPa/s", "syntax"},
      {"02_unknown_key.toml", "loop.period_hz", "period_hz = 50", "unknown key"},
      {"03_wrong_type.toml", "rt.priority", "priority = \"high\"", "expected an integer"},
      {"04_out_of_range.toml", "limits.p_trip_kpa", "p_trip_kpa = 2000.0", "out of range"},
      {"05_missing_section.toml", "limits", "", "required section is missing"},
      {"06_channel_count.toml", "sensor", "[[sensor]]", "4 entries for 5 HCS"},
      {"07_non_monotonic_calibration.toml", "sensor[2].calibration_counts", "7425.2, 7425.2",
       "must fall strictly"},
      {"08_bad_choice.toml", "hardware.backend", "backend = \"simulation\"", "not one of"},
      {"09_trip_below_pmax.toml", "limits.p_trip_kpa", "p_trip_kpa = 45.0", "above every p_max_kpa"},
      {"10_duplicate_mux_channel.toml", "sensor[4]", "# HCS 4", "shares bus /dev/i2c-1"},
      {"11_bad_model_parameter.toml", "model.mass_kg", "mass_kg = -0.025", "must be"},
      {"12_sample_period_mismatch.toml", "controller.sample_period_s", "sample_period_s = 0.01",
       "loop period"},
      {"13_program_target_count.toml", "program.target_mm", "target_mm = [15.0, 15.0, 15.0]",
       "3 values for 5 HCS"},
      {"14_calibration_length.toml", "sensor[1].calibration_counts",
       "calibration_counts = [59671.6, 7425.2, 3232.1]", "3 points"},
      // Values that passed before although they switch a safety check off or make the start fail obscurely.
      {"15_trip_above_full_scale.toml", "limits.p_trip_kpa", "p_trip_kpa = 150.0",
       "below [valve_node] full_scale_kpa"},
      {"16_stroke_guard_wide.toml", "limits.stroke_max_mm", "stroke_max_mm = 23.0", "at most 18.75 mm"},
      {"17_persistence_long.toml", "limits.persistence_periods", "persistence_periods = 1000",
       "longer than 100 ms"},
      {"18_heartbeat_timeout_long.toml", "valve_node.heartbeat_timeout_ms", "heartbeat_timeout_ms = 10000",
       "out of range [150, 1000]"},
      {"19_stuck_open_margin_large.toml", "valve_node.stuck_open_margin_kpa",
       "stuck_open_margin_kpa = 1000.0", "more than a quarter of p_max (12.5 kPa)"},
      {"20_stuck_periods_off.toml", "sensor[1].stuck_periods", "stuck_periods = 0",
       "out of range [10, 100000]"},
      {"21_rate_limit_never_acts.toml", "limits.rate_limit_kpa_per_s", "rate_limit_kpa_per_s = 1e6",
       "can never act"},
      {"22_socket_mode_other.toml", "socket.mode", "mode = 0o666", "\"other\" no access"},
      {"23_calibration_too_long.toml", "sensor[1].calibration_mm", "calibration_mm = [0, 0.025,",
       "1001 points, more than the limit of 1000"},
      {"24_plan_too_large.toml", "program.frequency_hz", "frequency_hz = 0.001",
       "needs 200000 samples (1000 s at 5 ms), above the limit of 100000 samples"},
      {"25_sensor_slower_than_loop.toml", "sensor[1].integration_time", "integration_time = \"8T\"",
       "samples every 40 ms"},
      {"26_regulation_beyond_stroke.toml", "program.target_mm", "target_mm = [100.0]",
       "100 mm is beyond the stroke (0..20 mm)"},
      {"27_peristalsis_beyond_stroke.toml", "program.amplitude_mm", "amplitude_mm = 15.0",
       "offset_mm + amplitude_mm = 25 mm is beyond the stroke (0..20 mm)"},
      {"28_self_test_timeout_long.toml", "limits.self_test_timeout_s", "self_test_timeout_s = 600.0",
       "out of range [0.1, 20]"},
      {"29_calibration_short_of_guard.toml", "sensor[1].calibration_mm", "calibration_mm = [0, 10, 20]",
       "short of [limits] stroke_max_mm"},
      {"30_sim_sensor_noise_free.toml", "plant.sensor_noise_counts", "sensor_noise_counts = 0.0",
       "stuck-sensor"},
      {"31_stuck_open_window_long.toml", "valve_node.stuck_open_window_periods",
       "stuck_open_window_periods = 100000", "longer than 1000 ms"},
      {"32_feedback_timeout_long.toml", "valve_node.feedback_timeout_ms", "feedback_timeout_ms = 10000",
       "out of range [10, 100]"},
      {"33_preset_beyond_stroke.toml", "program.name", "name = \"normal\"",
       "preset 'normal': 15 mm is beyond the stroke (0..10 mm)"},
      {"39_telemetry_every_zero.toml", "telemetry.every", "every = 0", "out of range [1, 10000]"},
      {"40_telemetry_compress_unknown.toml", "telemetry.compress", "compress = \"gzip\"", "not one of"},
      {"41_telemetry_two_rotations.toml", "telemetry.rotate_s", "rotate_s = 3600", "not both"},
      {"34_recovery_beyond_self_test.toml", "sensor[1].recovery_periods", "recovery_periods = 100",
       "self-test could never pass"},
      {"36_stroke_guard_below_stroke.toml", "limits.stroke_max_mm", "stroke_max_mm = 18.0",
       "at least the model's stroke"},
      {"37_stroke_guard_below_zero.toml", "limits.stroke_min_mm", "stroke_min_mm = -10.0", "at least -5 mm"},
      {"38_plant_regulator_slow.toml", "plant.regulator_time_constant_s", "regulator_time_constant_s = 1.0",
       "healthy valves would read stuck open"},
  };
  rispa::testing::ScratchDir scratch;
  for (const Broken& broken : kBroken) {
    const std::string path = kConfigs + broken.file;
    std::string err;
    const int code =
        rispa::testing::run({RISPAD_PATH, "--check-config", path}, scratch.file("broken"), nullptr, &err);
    INFO(broken.file << " -> " << err);
    CHECK(code == 2);
    const int line = broken.marker[0] == '\0' ? 1 : line_of(path, broken.marker);
    CHECK(err.find(path + ":" + std::to_string(line) + ":") != std::string::npos);
    if (broken.key[0] != '\0') CHECK(err.find("key '" + std::string(broken.key) + "'") != std::string::npos);
    CHECK(err.find(broken.why) != std::string::npos);
  }
}

TEST_CASE("check-config: usage errors exit 2, the valid base exits 0", "[daemon][config][e2e]") {
  rispa::testing::ScratchDir scratch;
  CHECK(rispa::testing::run({RISPAD_PATH, "--no-such-option"}, scratch.file("usage")) == 2);
  CHECK(rispa::testing::run({RISPAD_PATH, "--check-config", scratch.file("missing.toml")},
                            scratch.file("missing")) == 2);
  std::string base_err;
  const int base = rispa::testing::run({RISPAD_PATH, "--check-config", kConfigs + "valid_base.toml"},
                                       scratch.file("base"), nullptr, &base_err);
  INFO(base_err);
  CHECK(base == 0);
  // The hold after a program is planned in chunks: a long horizon no longer meets a sample limit.
  std::string hold_err;
  const int hold = rispa::testing::run({RISPAD_PATH, "--check-config", kConfigs + "valid_long_hold.toml"},
                                       scratch.file("hold"), nullptr, &hold_err);
  INFO(hold_err);
  CHECK(hold == 0);
}

TEST_CASE("check-config and start-up refuse a trajectory that is not a regular file, at once",
          "[daemon][config][e2e]") {
  rispa::testing::ScratchDir scratch;
  // valid_base.toml with its [program] replaced by a trajectory at `file`.
  const auto config_with_trajectory = [&](const std::string& file) {
    std::string base = rispa::testing::read_file(kConfigs + "valid_base.toml");
    base.erase(base.find("[program]"));
    const std::string path = scratch.file("trajectory.toml");
    std::ofstream(path) << base << "[program]\ntype = \"trajectory\"\nfile = \"" << file << "\"\n";
    return path;
  };
  const std::string fifo = scratch.file("trajectory.fifo");
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  // A FIFO blocked the reader until a writer came (for ever: --check-config never returned); a
  // directory read as an empty stream was "...:0: read error".
  for (const auto& [file, why] : {std::pair{fifo, "is a FIFO, not a regular file"},
                                  std::pair{scratch.path(), "is a directory, not a regular file"}}) {
    const std::string config = config_with_trajectory(file);
    std::string err;
    const int code = rispa::testing::run({RISPAD_PATH, "--check-config", config}, scratch.file("check"),
                                         nullptr, &err, std::chrono::milliseconds(10000));
    INFO(file << ": " << err);
    CHECK(code == 2);
    CHECK(err.find(file + ": " + why) != std::string::npos);
    const int start =
        rispa::testing::run({RISPAD_PATH, "--config", config, "--virtual-time", "--duration", "1"},
                            scratch.file("start"), nullptr, &err, std::chrono::milliseconds(10000));
    CHECK(start == 1);
    CHECK(err.find("cannot start: " + file + ": " + why) != std::string::npos);
  }
}
