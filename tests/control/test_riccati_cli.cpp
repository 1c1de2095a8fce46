// rispa-design riccati: the real binary on good and bad problem files.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../support/scratch_dir.hpp"
#include "../support/text_file.hpp"
#include "rispa/control/continuous_riccati.hpp"
#include "rispa/control/program_plan.hpp"

using rispa::testing::read_file;

namespace {

struct Run {
  int exit_code = -1;
  std::string out, err;
};

// One scratch directory for the whole run, removed at exit.
std::filesystem::path temp_dir() {
  static const rispa::testing::ScratchDir dir("rispa-riccati-cli");
  return dir.path();
}

Run run_problem(const std::string& name, const std::string& toml) {
  const auto dir = temp_dir();
  const auto file = dir / (name + ".toml");
  std::ofstream(file) << toml;
  const auto out = dir / (name + ".out"), err = dir / (name + ".err");
  const std::string cmd = std::string("'") + RISPA_DESIGN_EXE + "' riccati '" + file.string() + "' >'" +
                          out.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  Run r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_file(out);
  r.err = read_file(err);
  return r;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, sep)) parts.push_back(item);
  return parts;
}

std::string matrix_toml(const Eigen::MatrixXd& m) {
  std::ostringstream s;
  s.precision(17);
  s << "[";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    s << (i ? ", [" : "[");
    for (Eigen::Index j = 0; j < m.cols(); ++j) s << (j ? ", " : "") << m(i, j);
    s << "]";
  }
  s << "]";
  return s.str();
}

}  // namespace

TEST_CASE("riccati CLI: scalar problem against the analytic P(tau) = tanh(tau)") {
  // a = 0, b = 1, q = 1, r = 1, F = 0: dP/dtau = 1 - P^2.
  const Run r = run_problem(
      "scalar", "A = [[0.0]]\nB = [[1]]\nQ = [[1]]\nR = [[1]]\nF = [[0]]\ntaus = [0, 0.5, 1, 3]\n");
  REQUIRE(r.exit_code == 0);
  const auto lines = split(r.out, '\n');
  REQUIRE(lines.size() == 5);
  CHECK(lines[0] == "tau,P_1_1");
  const double taus[] = {0.0, 0.5, 1.0, 3.0};
  for (int k = 0; k < 4; ++k) {
    const auto fields = split(lines[static_cast<std::size_t>(k) + 1], ',');
    REQUIRE(fields.size() == 2);
    CHECK(std::stod(fields[0]) == taus[k]);
    CHECK(std::stod(fields[1]) == Approx(std::tanh(taus[k])).epsilon(1e-13).margin(1e-15));
  }
  // 17 significant digits.
  const auto row = split(lines[2], ',');
  CHECK(row[1].find('e') == std::string::npos);
  CHECK(row[1].size() >= 18);
}

TEST_CASE("riccati CLI: the stiff 4x4 HCS problem, header row-major, equal to the library") {
  const auto m = rispa::control::design_model(rispa::model::HcsParameters{}, 0.0, 0.0);
  const Eigen::Matrix4d a = m.a.topLeftCorner<4, 4>();
  const Eigen::Vector4d b = m.a.block<4, 1>(0, 4);
  const Eigen::Matrix4d q = Eigen::Vector4d(1.0, 1e-6, 1e-3, 1e-3).asDiagonal();
  Eigen::Matrix4d f = Eigen::Matrix4d::Zero();
  f(0, 0) = 1000.0;
  std::string toml = "A = " + matrix_toml(a) + "\nB = " + matrix_toml(b) + "\nQ = " + matrix_toml(q) +
                     "\nR = [[0.02]]\nF = " + matrix_toml(f) + "\ntaus = [0.0, 0.01, 0.5, 3.0]\n";
  const Run r = run_problem("hcs", toml);
  REQUIRE(r.exit_code == 0);
  const auto lines = split(r.out, '\n');
  REQUIRE(lines.size() == 5);
  const auto header = split(lines[0], ',');
  REQUIRE(header.size() == 17);
  CHECK(header[1] == "P_1_1");
  CHECK(header[2] == "P_1_2");
  CHECK(header[5] == "P_2_1");
  CHECK(header[16] == "P_4_4");
  const auto dre =
      rispa::control::ContinuousDre::create(a, b, q, Eigen::Matrix<double, 1, 1>::Constant(0.02), f);
  REQUIRE(dre.ok());
  const double taus[] = {0.0, 0.01, 0.5, 3.0};
  for (int k = 0; k < 4; ++k) {
    const auto fields = split(lines[static_cast<std::size_t>(k) + 1], ',');
    REQUIRE(fields.size() == 17);
    const Eigen::Matrix4d p = dre.value.p(taus[k]);
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        CHECK(std::stod(fields[static_cast<std::size_t>(1 + 4 * i + j)]) ==
              Approx(p(i, j)).epsilon(1e-15).margin(1e-12 * p.norm()));
  }
}

TEST_CASE("riccati CLI: bad problems exit with code 2 and one line naming the problem") {
  const std::string ok_b = "B = [[0], [1]]\n", ok_r = "R = [[1]]\n", ok_q = "Q = [[1, 0], [0, 1]]\n",
                    ok_f = "F = [[0, 0], [0, 0]]\n", ok_a = "A = [[0, 1], [-2, -3]]\n",
                    ok_t = "taus = [0, 1]\n";
  struct Case {
    const char* name;
    std::string toml;
    const char* expect;
  };
  const Case cases[] = {
      {"ragged", "A = [[0, 1], [-2]]\n" + ok_b + ok_q + ok_r + ok_f + ok_t, "row 2"},
      {"b_rows", ok_a + "B = [[0], [1], [2]]\n" + ok_q + ok_r + ok_f + ok_t, "B has 3 rows"},
      {"q_size", ok_a + ok_b + "Q = [[1]]\n" + ok_r + ok_f + ok_t, "Q must be 2 x 2"},
      {"q_asym", ok_a + ok_b + "Q = [[1, 0.5], [0, 1]]\n" + ok_r + ok_f + ok_t, "Q is not symmetric"},
      {"q_indef", ok_a + ok_b + "Q = [[1, 0], [0, -1]]\n" + ok_r + ok_f + ok_t,
       "Q is not positive semidefinite"},
      {"f_indef", ok_a + ok_b + ok_q + ok_r + "F = [[-1, 0], [0, 0]]\n" + ok_t,
       "F is not positive semidefinite"},
      {"r_zero", ok_a + ok_b + ok_q + "R = [[0]]\n" + ok_f + ok_t, "R is not positive definite"},
      {"nan", "A = [[0, 1], [nan, -3]]\n" + ok_b + ok_q + ok_r + ok_f + ok_t, "NaN"},
      {"unstab", "A = [[1, 0], [0, -1]]\nB = [[0], [1]]\n" + ok_q + ok_r + ok_f + ok_t, "not stabilisable"},
      {"neg_tau", ok_a + ok_b + ok_q + ok_r + ok_f + "taus = [0, -1]\n", "negative"},
      {"missing", ok_a + ok_b + ok_q + ok_r + ok_t, "F: required"},
      {"too_big",
       "A = " + matrix_toml(Eigen::MatrixXd::Identity(9, 9) * -1.0) +
           "\nB = " + matrix_toml(Eigen::MatrixXd::Ones(9, 1)) +
           "\nQ = " + matrix_toml(Eigen::MatrixXd::Identity(9, 9)) + "\n" + ok_r +
           "F = " + matrix_toml(Eigen::MatrixXd::Zero(9, 9)) + "\n" + ok_t,
       "at most 8"},
      {"syntax", "A = [[0, 1]\n", "syntax"},
  };
  for (const Case& c : cases) {
    const Run r = run_problem(c.name, c.toml);
    INFO(c.name << ": " << r.err);
    CHECK(r.exit_code == 2);
    CHECK(r.out.empty());
    CHECK(r.err.find(c.expect) != std::string::npos);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  }
}
