// Runs the real `rispa-design step` and measures its CSV (the step-response acceptance).

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../support/temp_file.hpp"

using rispa::testing::TempFile;

namespace {

struct Csv {
  std::vector<std::string> header;
  std::vector<double> t;
  std::vector<std::vector<double>> columns;  // r1..rN
};

Csv read_csv(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in);
  Csv csv;
  std::string line;
  REQUIRE(std::getline(in, line));
  std::stringstream header(line);
  for (std::string field; std::getline(header, field, ',');) csv.header.push_back(field);
  csv.columns.resize(csv.header.size() - 1);
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::string field;
    std::getline(row, field, ',');
    csv.t.push_back(std::stod(field));
    for (auto& column : csv.columns) {
      REQUIRE(std::getline(row, field, ','));
      column.push_back(std::stod(field));
    }
  }
  return csv;
}

int run_step(const std::string& arguments) {
  const std::string command = std::string("'") + RISPA_DESIGN_BINARY + "' step " + arguments + " 2>/dev/null";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Linear interpolation of the time at which y crosses `level` between samples k - 1 and k.
double crossing(const std::vector<double>& t, const std::vector<double>& y, std::size_t k, double level) {
  return t[k - 1] + (level - y[k - 1]) / (y[k] - y[k - 1]) * (t[k] - t[k - 1]);
}

struct StepFigures {
  double final_mm;
  double rise_s;      // 10 % to 90 %
  double settling_s;  // last entry into the ±2 % band
};

StepFigures measure(const std::vector<double>& t, const std::vector<double>& y) {
  const double final_mm = y.back();
  std::size_t k10 = 1;
  while (y[k10] < 0.1 * final_mm) ++k10;
  std::size_t k90 = k10;
  while (y[k90] < 0.9 * final_mm) ++k90;
  std::size_t last_outside = 0;
  for (std::size_t k = 0; k < y.size(); ++k) {
    if (std::abs(y[k] - final_mm) > 0.02 * final_mm) last_outside = k;
  }
  REQUIRE(last_outside + 1 < y.size());
  const double band_edge = final_mm * (y[last_outside] < final_mm ? 0.98 : 1.02);
  return {final_mm, crossing(t, y, k90, 0.9 * final_mm) - crossing(t, y, k10, 0.1 * final_mm),
          crossing(t, y, last_outside + 1, band_edge)};
}

}  // namespace

TEST_CASE("rispa-design step: the default plant at 50 kPa matches the paper's fitted step response") {
  const TempFile out("step.csv", "");
  REQUIRE(run_step("--pressure-kpa 50 --duration 10 --sample-period 0.001 --out '" + out.path() + "'") == 0);
  const Csv csv = read_csv(out.path());
  REQUIRE(csv.header == std::vector<std::string>{"t", "r1", "r2", "r3", "r4", "r5"});
  REQUIRE(csv.t.size() == 10001);
  CHECK(csv.t.back() == Approx(10.0));
  for (const auto& r : csv.columns) {
    CHECK(r.front() == 0.0);
    const StepFigures figures = measure(csv.t, r);
    INFO("final " << figures.final_mm << " mm, rise " << figures.rise_s << " s, settling "
                  << figures.settling_s << " s");
    CHECK(figures.final_mm == Approx(20.0).margin(0.1));
    CHECK(figures.rise_s == Approx(1.10).epsilon(0.03));
    CHECK(figures.settling_s == Approx(1.95).epsilon(0.03));
  }
}

TEST_CASE("rispa-design step: uses the configuration's [model] and [plant]") {
  const TempFile config("step.toml",
                        "[model]\nring_count = 2\n[plant]\nstiffness_n_per_m_scale = 1.25\n"
                        "regulator_time_constant_s = 0.0\n[other]\nignored = true\n");
  const TempFile out("step2.csv", "");
  REQUIRE(run_step("--config '" + config.path() + "' --pressure-kpa 30 --duration 8 --out '" + out.path() +
                   "'") == 0);
  const Csv csv = read_csv(out.path());
  REQUIRE(csv.columns.size() == 10);
  CHECK(csv.t[1] == Approx(0.01));  // the default row interval
  // 30 kPa on a 25 % stiffer plant: 12 mm / 1.25, with the time constant c / k 25 % shorter.
  for (const auto& r : csv.columns) {
    const StepFigures figures = measure(csv.t, r);
    CHECK(figures.final_mm == Approx(12.0 / 1.25).epsilon(1e-3));
    CHECK(figures.rise_s == Approx(std::log(9.0) * 0.5 / 1.25).epsilon(0.02));
  }
}

TEST_CASE("rispa-design step: refuses bad input") {
  const TempFile out("step3.csv", "");
  CHECK(run_step("--pressure-kpa 50 --out '" + out.path() + "'") != 0);                // no duration
  CHECK(run_step("--pressure-kpa 150 --duration 1 --out '" + out.path() + "'") != 0);  // above full scale
  CHECK(run_step("--config /nonexistent.toml --pressure-kpa 5 --duration 1 --out x") != 0);
  const TempFile bad("bad.toml", "[model]\nmass_kg = -1\n");
  CHECK(run_step("--config '" + bad.path() + "' --pressure-kpa 5 --duration 1 --out '" + out.path() + "'") !=
        0);
}
