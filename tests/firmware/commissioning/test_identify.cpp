// `rispactl identify` and `rispactl reload-model` against rispad (virtual time) on simulated rigs whose
// per-HCS parameters the model does not know (random_rig.hpp): after the sensor calibration and a restart,
// the identified model recovers each HCS's k and c within 3 % and tau within 10 %, and reload-model makes it
// the model in use; identify is refused unless rispad is idle and healthy, a fault during it vents the rig
// and aborts it with the reason, writing nothing; a broken model file is refused and the old model kept.

#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "commissioning_steps.hpp"
#include "process.hpp"
#include "random_rig.hpp"
#include "rispa/config/includes.hpp"
#include "rispa/daemon/configuration.hpp"
#include "rispa/daemon/daemon.hpp"
#include "rispactl_run.hpp"
#include "rispad_instance.hpp"
#include "telemetry_csv.hpp"

using namespace std::chrono_literals;

namespace {

using rispa::testing::read_file;
using rispa::testing::RispadInstance;
using rispa::testing::ScratchDir;

const std::vector<std::string> kVirtualTime = {"--virtual-time"};
// rispactl's own bound for a command that builds a plan is 30 s: a build under qemu-aarch64 with another
// emulated test beside it (scripts/cross-test) takes longer. The tests here check results, not build time.
const std::string kSlowBuild = "--timeout-ms 180000 ";

double relative_error(double estimate, double truth) { return std::abs(estimate / truth - 1.0); }

// Loads a 15 mm travelling wave at 0.5 Hz, arms it, and disarms it after 12 s of program time.
void run_peristalsis(RispadInstance& rispad, const ScratchDir& scratch) {
  const auto program = rispa::testing::rispactl(
      rispad.socket(), kSlowBuild + "program peristalsis frequency_hz=0.5 amplitude_mm=15",
      scratch.file("program.out"));
  INFO(program.out);
  REQUIRE(program.code == 0);
  const auto arm = rispa::testing::rispactl(rispad.socket(), kSlowBuild + "arm", scratch.file("arm.out"));
  INFO(arm.out);
  REQUIRE(arm.code == 0);
  const nlohmann::json ran = rispad.wait_status(
      [](const nlohmann::json& s) {
        return s.value("state", "") == "running" && s.at("program").value("t_s", 0.0) > 12.0;
      },
      60000ms);
  REQUIRE(ran.value("state", "") == "running");
  REQUIRE(rispad.request({{"cmd", "disarm"}}).value("ok", false));
  REQUIRE(rispad.wait_state("idle").value("state", "") == "idle");
}

// The ring's RMSE (true - reference, mean over the HCS) of the telemetry's last span of running rows, from
// program time 2 s (after the wave's first period).
double last_run_rmse_mm(const std::string& telemetry, std::size_t hcs_count) {
  const rispa::testing::TelemetryCsv csv(telemetry);
  std::size_t first = csv.size();
  for (std::size_t row = csv.size(); row-- > 0;) {
    if (csv.text(row, "state") == "running") {
      first = row;
    } else if (first != csv.size()) {
      break;
    }
  }
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t row = first; row < csv.size() && csv.text(row, "state") == "running"; ++row) {
    if (row > first) {  // no row of the span dropped: one period apart
      INFO(telemetry << " row " << row);
      REQUIRE(csv.number(row, "program_t") - csv.number(row - 1, "program_t") == Approx(0.02).margin(1e-6));
    }
    if (csv.number(row, "program_t") < 2.0) continue;
    for (std::size_t i = 1; i <= hcs_count; ++i) {
      const double e =
          csv.number(row, "true" + std::to_string(i)) - csv.number(row, "ref" + std::to_string(i));
      sum += e * e;
      ++n;
    }
  }
  INFO(telemetry << ": " << csv.size() << " rows, the last running span from row " << first << ", last state "
                 << (csv.size() > 0 ? csv.text(csv.size() - 1, "state") : std::string("none")));
  REQUIRE(n > 0);
  return std::sqrt(sum / static_cast<double>(n));
}

// rispad on `config` (virtual time, telemetry on) runs the 0.5 Hz wave; returns its RMSE.
double peristalsis_rmse_mm(const ScratchDir& scratch, const std::string& name, const std::string& config,
                           std::size_t hcs_count) {
  const std::string telemetry = scratch.file(name + ".csv");
  {
    RispadInstance rispad(scratch, name, {"--virtual-time", "--telemetry", telemetry}, {}, config);
    REQUIRE(rispad.wait_state("idle").value("state", "") == "idle");
    run_peristalsis(rispad, scratch);
    // SIGTERM ends the file (the instance's destructor would kill rispad). In virtual time the idle loop
    // outruns the writer while the commands come, so rows of the idle spans may be dropped (exit code 3);
    // last_run_rmse_mm checks that the running span is whole.
    rispad.process().signal(SIGTERM);
    const int code = rispad.process().wait_for(20000ms);
    REQUIRE((code == 0 || code == rispa::daemon::kExitTelemetryLost));
  }
  return last_run_rmse_mm(telemetry, hcs_count);
}

// The random rig's plant given in absolute values (its *_scale keys multiply the [model], which the
// identification then changes): the same plant in every rispad started on `config` after the identification.
void pin_plant(const std::string& config, const rispa::model::RingParameters& plant) {
  std::istringstream in(read_file(config));
  std::ostringstream out;
  out.precision(17);
  std::size_t hcs = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("index = ", 0) == 0) hcs = std::stoul(line.substr(8));
    const auto absolute = [&](const std::string& key, double value) {
      if (line.rfind(key + "_scale = ", 0) != 0) return false;
      out << key << " = " << value << "\n";
      return true;
    };
    const auto& truth = plant.hcs.at(hcs == 0 ? 0 : hcs - 1);
    if (absolute("mass_kg", truth.mass_kg) || absolute("stiffness_n_per_m", truth.stiffness_n_per_m) ||
        absolute("damping_n_s_per_m", truth.damping_n_s_per_m))
      continue;
    out << line << "\n";
  }
  rispa::testing::write_file(config, out.str());
}

// The configuration `config` with the simulated plant's own parameters as the model (what no identification
// can beat): identified_model.toml's include replaced by one of the truth.
std::string true_model_config(const ScratchDir& scratch, const std::string& config,
                              const rispa::model::RingParameters& plant) {
  std::ostringstream model;
  for (std::size_t i = 0; i < plant.hcs.size(); ++i) {
    const auto& hcs = plant.hcs[i];
    model << "[[model.hcs]]\nindex = " << i + 1 << "\nmass_kg = " << hcs.mass_kg
          << "\nstiffness_n_per_m = " << hcs.stiffness_n_per_m
          << "\ndamping_n_s_per_m = " << hcs.damping_n_s_per_m
          << "\nregulator_lag_s = " << hcs.regulator_lag_s << "\n";
  }
  rispa::testing::write_file(scratch.file("true_model.toml"), model.str());
  std::string text = read_file(config);
  const std::size_t at = text.find("\"identified_model.toml\"");
  REQUIRE(at != std::string::npos);
  text.replace(at, std::string("\"identified_model.toml\"").size(), "\"true_model.toml\"");
  const std::string path = scratch.file("rig_true.toml");
  rispa::testing::write_file(path, text);
  return path;
}

}  // namespace

TEST_CASE("identify then reload-model recovers k, c and tau of every HCS on random simulated rigs",
          "[commissioning][process][identify]") {
  for (const unsigned seed : rispa::testing::kCommissioningRigSeeds) {
    ScratchDir scratch("rispa-identify");
    const std::string config = rispa::testing::write_random_rig(scratch, seed);
    const auto truth = rispa::daemon::load_configuration(config);  // the plant rispad simulates
    pin_plant(config, truth.plant->parameters);
    REQUIRE(rispa::daemon::load_configuration(config).plant->parameters.hcs[4].stiffness_n_per_m ==
            Approx(truth.plant->parameters.hcs[4].stiffness_n_per_m).epsilon(1e-12));
    {
      RispadInstance rispad(scratch, "calibrating", kVirtualTime, {}, config);
      rispa::testing::calibrate_sensors_when_idle(rispad, scratch.file("calibrate.out"));
    }
    // The calibrated rig on the nominal model, for the comparison at the end.
    const double nominal_rmse = peristalsis_rmse_mm(scratch, "nominal", config, truth.hcs_count());
    // Restarted on the calibrated tables (the plant is pinned above: the same in every start).
    RispadInstance rispad(scratch, "rispad", kVirtualTime, {}, config);
    REQUIRE(rispad.wait_state("idle").value("state", "") == "idle");
    const auto started = std::chrono::steady_clock::now();
    const auto run = rispa::testing::rispactl(
        rispad.socket(),
        "identify --json " + scratch.file("report.json") + " --record " + scratch.file("record.csv"),
        scratch.file("identify.out"));
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    INFO(run.out);
    REQUIRE(run.code == 0);
    std::cout << "[identify] seed " << seed << " (" << wall_s << " s wall, virtual time):\n" << run.out;
    CHECK(read_file(config).find("identified_model.toml") != std::string::npos);
    const auto identified = rispa::daemon::load_configuration(config);
    for (std::size_t i = 0; i < identified.hcs_count(); ++i) {
      const auto& fit = identified.model.hcs[i];
      const auto& plant = truth.plant->parameters.hcs[i];
      const double k = relative_error(fit.stiffness_n_per_m, plant.stiffness_n_per_m);
      const double c = relative_error(fit.damping_n_s_per_m, plant.damping_n_s_per_m);
      const double tau = relative_error(fit.regulator_lag_s, plant.regulator_lag_s);
      std::cout << "[identify] seed " << seed << " HCS " << i + 1 << ": k off model "
                << 100.0 * (plant.stiffness_n_per_m / truth.model.hcs[i].stiffness_n_per_m - 1.0)
                << " %, error " << 100.0 * k << " %; c off "
                << 100.0 * (plant.damping_n_s_per_m / truth.model.hcs[i].damping_n_s_per_m - 1.0)
                << " %, error " << 100.0 * c << " %; tau off "
                << 100.0 * (plant.regulator_lag_s / truth.model.hcs[i].regulator_lag_s - 1.0) << " %, error "
                << 100.0 * tau << " %\n";
      CHECK(k < 0.03);
      CHECK(c < 0.03);
      CHECK(tau < 0.10);
    }
    // Each HCS's Bode plot from the record and the report (scripts/identification_bode.py, Debian's python3
    // and matplotlib).
    const std::string bode = std::string("/usr/bin/python3 '") + RISPA_SOURCE_DIR +
                             "/scripts/identification_bode.py' --report '" + scratch.file("report.json") +
                             "' --telemetry '" + scratch.file("record.csv") + "' --out-dir '" +
                             scratch.path() + "' >'" + scratch.file("bode.out") + "' 2>&1";
    const int bode_code = std::system(bode.c_str());
    INFO(read_file(scratch.file("bode.out")));
    CHECK(bode_code == 0);
    for (std::size_t i = 1; i <= truth.hcs_count(); ++i) {
      const std::string png = scratch.file("bode_hcs" + std::to_string(i) + ".png");
      CHECK((std::filesystem::exists(png) && std::filesystem::file_size(png) > 10000));
    }
    const auto reload =
        rispa::testing::rispactl(rispad.socket(), kSlowBuild + "reload-model", scratch.file("reload.out"));
    INFO(reload.out);
    REQUIRE(reload.code == 0);
    const nlohmann::json status = rispad.request({{"cmd", "status"}});
    CHECK(status.at("model").at("reloads") == 1);
    // Step 5: a peristalsis run planned on the reloaded model arms from rest and runs.
    run_peristalsis(rispad, scratch);
    // The acceptance's comparison at 0.5 Hz: the identified model against the nominal one (the calibrated
    // rig before identification) and against the plant's own parameters as the model.
    const std::size_t n = truth.hcs_count();
    const double identified_rmse = peristalsis_rmse_mm(scratch, "identified", config, n);
    const double true_rmse =
        peristalsis_rmse_mm(scratch, "true", true_model_config(scratch, config, truth.plant->parameters), n);
    std::cout << "[identify] seed " << seed << " peristalsis 0.5 Hz RMSE: nominal " << nominal_rmse
              << " mm, identified " << identified_rmse << " mm, true parameters " << true_rmse << " mm\n";
    CHECK(identified_rmse <= 1.05 * true_rmse);
    CHECK(identified_rmse < nominal_rmse);
  }
}

TEST_CASE("identify is refused unless rispad is idle and healthy, and writes nothing",
          "[commissioning][process][identify]") {
  ScratchDir scratch("rispa-identify-refused");
  const std::string config = rispa::testing::write_random_rig(scratch, 7, true);
  const std::string original = read_file(config);
  RispadInstance rispad(scratch, "rispad", {}, {}, config);
  REQUIRE(rispad.wait_state("running").value("state", "") == "running");
  auto run = rispa::testing::rispactl(rispad.socket(), "identify", scratch.file("a"));
  CHECK(run.code == 1);
  CHECK(run.out.find("only while rispad is idle and healthy (it is running)") != std::string::npos);
  CHECK(run.out.find("nothing written") != std::string::npos);
  run = rispa::testing::rispactl(rispad.socket(), kSlowBuild + "reload-model", scratch.file("r"));
  CHECK(run.code == 1);
  CHECK(run.out.find("refused while rispad is running (disarm first)") != std::string::npos);

  REQUIRE(rispad.request({{"cmd", "disarm"}}).value("ok", false));
  REQUIRE(rispad.wait_state("idle").value("state", "") == "idle");
  REQUIRE(rispad.request({{"cmd", "inject"}, {"fault", "sensor_stuck"}, {"hcs", 2}}).value("ok", false));
  REQUIRE(!rispad.wait_status([](const nlohmann::json& s) { return !s.at("faults").empty(); })
               .at("faults")
               .empty());
  run = rispa::testing::rispactl(rispad.socket(), "identify", scratch.file("b"));
  INFO(run.out);
  CHECK(run.code == 1);
  CHECK((run.out.find("(it is safe)") != std::string::npos ||
         run.out.find("needs a healthy rig") != std::string::npos));
  CHECK(!std::filesystem::exists(scratch.file("identified_model.toml")));
  CHECK(read_file(config) == original);
}

TEST_CASE("a fault during identify vents the rig and aborts it with the reason, writing nothing",
          "[commissioning][process][identify]") {
  ScratchDir scratch("rispa-identify-fault");
  const std::string config = rispa::testing::write_random_rig(scratch, 9);
  const std::string original = read_file(config);
  RispadInstance rispad(scratch, "rispad", kVirtualTime, {}, config);
  REQUIRE(rispad.wait_state("idle").value("state", "") == "idle");
  // 20 s into the identification (HCS 1's excitation, 0 .. 111 s), HCS 1's sensor sticks. Scheduled on
  // the program clock: a virtual-time rig runs the 555 s in a fraction of a second, faster than any poll.
  REQUIRE(rispa::testing::rispactl(rispad.socket(), "inject sensor_stuck hcs=1 at_s=20",
                                   scratch.file("inject.out"))
              .code == 0);
  const auto run = rispa::testing::rispactl(rispad.socket(), "identify", scratch.file("identify.out"));
  INFO(run.out);
  CHECK(run.code == 1);
  CHECK(run.out.find("identification aborted by sensor_stale on HCS 1") != std::string::npos);
  CHECK(run.out.find("rispad vented the rig") != std::string::npos);
  CHECK(run.out.find("nothing written") != std::string::npos);
  const nlohmann::json status = rispad.request({{"cmd", "status"}});
  CHECK(status.value("state", "") == "safe");
  CHECK(status.value("valve_enable", true) == false);
  CHECK(!std::filesystem::exists(scratch.file("identified_model.toml")));
  CHECK(read_file(config) == original);
}

TEST_CASE("reload-model refuses a broken model file and keeps the model in use",
          "[commissioning][process][identify]") {
  ScratchDir scratch("rispa-reload-broken");
  const std::string config = rispa::testing::write_random_rig(scratch, 5);
  RispadInstance rispad(scratch, "rispad", kVirtualTime, {}, config);
  REQUIRE(rispad.wait_state("idle").value("state", "") == "idle");
  rispa::testing::write_file(scratch.file("identified_model.toml"),
                             "[[model.hcs]]\nindex = 2\nstiffness_n_per_m = -5.0\n");
  REQUIRE(rispa::config::add_include(config, "identified_model.toml"));
  const auto run =
      rispa::testing::rispactl(rispad.socket(), kSlowBuild + "reload-model", scratch.file("reload.out"));
  INFO(run.out);
  CHECK(run.code == 1);
  CHECK(run.out.find("identified_model.toml") != std::string::npos);
  CHECK(run.out.find("stiffness_n_per_m") != std::string::npos);
  CHECK(run.out.find("the model in use is kept") != std::string::npos);
  const nlohmann::json status = rispad.request({{"cmd", "status"}});
  CHECK(status.at("model").at("reloads") == 0);
  // The old model still plans: a program loads and arms.
  CHECK(rispa::testing::rispactl(rispad.socket(),
                                 kSlowBuild + "program peristalsis frequency_hz=0.5 amplitude_mm=15",
                                 scratch.file("program.out"))
            .code == 0);
  CHECK(rispa::testing::rispactl(rispad.socket(), kSlowBuild + "arm", scratch.file("arm.out")).code == 0);
  CHECK(rispad.wait_state("running").value("state", "") == "running");
}
