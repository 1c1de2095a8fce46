// The whole stroke end to end (issue 14): rispad in virtual time on rigs 15-30 % off the model, set in
// [plant] of config/sim.toml. A target at the stroke end on a softer, slower rig is held offset-free; one the
// rig cannot reach shows its time at the pressure limit (telemetry `sat`, a log line, optionally the
// pressure_saturated fault); the telemetry `ref` is what the controller tracks and `ref_requested` the
// program's reference.

#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "process.hpp"
#include "sim_config.hpp"
#include "telemetry_csv.hpp"

namespace {

using rispa::testing::kHcs;

using rispa::testing::replace_once;

// config/sim.toml with the rig's stiffness, damping and mass scaled as given and `limits` added to [limits].
std::string rig_config(const rispa::testing::ScratchDir& scratch, double stiffness, double damping,
                       double mass, const std::string& limits = "") {
  std::string text = rispa::testing::read_file(std::string(RISPA_SOURCE_DIR) + "/config/sim.toml");
  replace_once(text, "stiffness_n_per_m_scale = 1.1",
               "stiffness_n_per_m_scale = " + std::to_string(stiffness));
  replace_once(text, "damping_n_s_per_m_scale = 0.9", "damping_n_s_per_m_scale = " + std::to_string(damping));
  replace_once(text, "mass_kg_scale = 1.1", "mass_kg_scale = " + std::to_string(mass));
  if (!limits.empty())
    replace_once(text, "self_test_timeout_s = 2.0", "self_test_timeout_s = 2.0\n" + limits);
  const std::string path = scratch.write("rig.toml", text);
  return path;
}

struct Run {
  std::string err;
  rispa::testing::TelemetryCsv csv;
};

// rispad on `config` running `program` for duration_s of virtual time; it must exit with `expected_code`.
Run run(const rispa::testing::ScratchDir& scratch, const std::string& config, const std::string& program,
        double duration_s, int expected_code = 0) {
  const std::string csv = scratch.file("telemetry.csv");
  std::string err;
  const int code = rispa::testing::run(
      {RISPAD_PATH, "--config", config, "--virtual-time", "--duration", std::to_string(duration_s),
       "--telemetry", csv, "--program", program, "--socket", scratch.file("rispad.sock")},
      scratch.file("rispad"), nullptr, &err);
  INFO(err);
  REQUIRE(code == expected_code);
  return {err, rispa::testing::TelemetryCsv(csv)};
}

// The mean of column prefix+i over the rows with t in [from_s, to_s].
double mean(const rispa::testing::TelemetryCsv& csv, const std::string& column, double from_s, double to_s) {
  double sum = 0.0;
  int n = 0;
  for (std::size_t row = 0; row < csv.size(); ++row) {
    const double t = csv.number(row, "t");
    if (t < from_s || t > to_s) continue;
    sum += csv.number(row, column);
    ++n;
  }
  return n > 0 ? sum / n : std::nan("");
}

}  // namespace

TEST_CASE(
    "stroke end: a regulation to 20 mm on a rig with stiffness 0.85, damping 1.2, mass 1.2 settles within "
    "0.05 mm",
    "[daemon][e2e][stroke]") {
  rispa::testing::ScratchDir scratch;
  const Run r = run(scratch, rig_config(scratch, 0.85, 1.2, 1.2),
                    R"({"type":"regulation","target_mm":20,"time_s":3})", 8.0);
  for (std::size_t i = 1; i <= kHcs; ++i) {
    const double held_mm = mean(r.csv, "true" + std::to_string(i), 6.0, 7.9);
    INFO("HCS " << i << " holds " << held_mm << " mm");
    CHECK(std::abs(held_mm - 20.0) < 0.05);
  }
}

TEST_CASE(
    "stroke end: a target out of the rig's reach is flagged: sat columns, status, a log line; a fault on "
    "request",
    "[daemon][e2e][saturation]") {
  rispa::testing::ScratchDir scratch;
  // 30 % stiffer: 20 mm needs 65 kPa, the limit is 50 kPa.
  const std::string program = R"({"type":"regulation","target_mm":20,"time_s":3})";
  {
    const Run r = run(scratch, rig_config(scratch, 1.3, 1.0, 1.0, "saturation_warn_s = 2.0"), program, 6.0);
    INFO(r.err);
    CHECK(r.err.find("HCS at its pressure limit for [limits] saturation_warn_s") != std::string::npos);
    CHECK(r.err.find("hcs=1") != std::string::npos);
    // Saturated from the start of the rise: about the run's 6 s (less self-test and the first rise's
    // periods).
    const std::size_t last = r.csv.size() - 2;  // the last row is after the end's disarm
    for (std::size_t i = 1; i <= kHcs; ++i) {
      const double sat_s = r.csv.number(last, "sat" + std::to_string(i));
      INFO("HCS " << i << ": saturated " << sat_s << " s");
      CHECK(sat_s > 4.5);
      CHECK(sat_s < 6.0);
    }
  }
  {
    const Run r =
        run(scratch, rig_config(scratch, 1.3, 1.0, 1.0, "saturation_fault_s = 3.0"), program, 6.0, 1);
    INFO(r.err);
    CHECK(r.err.find("fault pressure_saturated: safe state, all channels vented") != std::string::npos);
    const std::size_t last = r.csv.size() - 1;
    CHECK(r.csv.text(last, "state") == "safe");
    CHECK(r.csv.text(last, "faults") == "pressure_saturated");
    for (std::size_t i = 1; i <= kHcs; ++i) CHECK(r.csv.number(last, "cmd" + std::to_string(i)) == 0.0);
    // It tripped after 3 s at the limit, not before.
    for (std::size_t row = 0; row < r.csv.size(); ++row) {
      if (r.csv.number(row, "sat1") < 2.9) CHECK(r.csv.text(row, "faults").empty());
    }
  }
}

TEST_CASE("telemetry: ref is what the controller tracks, ref_requested the program's reference",
          "[daemon][e2e][telemetry]") {
  rispa::testing::ScratchDir scratch;
  // A finite-time regulation regulates straight to its target; the program's own reference is a smooth path.
  const Run r = run(scratch, rig_config(scratch, 1.1, 0.9, 1.1),
                    R"({"type":"regulation","target_mm":15,"time_s":3})", 4.0);
  bool seen_midway = false;
  for (std::size_t row = 0; row < r.csv.size(); ++row) {
    if (r.csv.text(row, "state") != "running") continue;
    const double program_t = r.csv.number(row, "program_t");
    for (std::size_t i = 1; i <= kHcs; ++i) {
      const std::string k = std::to_string(i);
      CHECK(r.csv.number(row, "ref" + k) == Approx(15.0).margin(1e-9));
      if (std::abs(program_t - 1.5) < 0.005) {
        CHECK(r.csv.number(row, "ref_requested" + k) == Approx(7.5).margin(0.01));
        seen_midway = true;
      }
    }
  }
  CHECK(seen_midway);
  // A peristalsis tracks its wave: the two columns agree.
  const Run wave = run(scratch, rig_config(scratch, 1.1, 0.9, 1.1),
                       R"({"type":"peristalsis","frequency_hz":0.5,"amplitude_mm":10})", 3.0);
  for (std::size_t row = 0; row < wave.csv.size(); ++row) {
    CHECK(wave.csv.number(row, "ref1") == Approx(wave.csv.number(row, "ref_requested1")).margin(1e-9));
  }
}
