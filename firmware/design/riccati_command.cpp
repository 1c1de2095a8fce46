// rispa-design riccati PROBLEM.toml: the finite-horizon DRE solution P(tau) of a small LQ problem, in the
// closed form of control/continuous_riccati.hpp, as CSV on stdout. Exit code 2 and one line on stderr for a
// bad problem.
//
//   A = [[0, 1], [-2, -3]]    # n x n, n <= 8 (arrays of rows)
//   B = [[0], [1]]            # n x m, m <= 4
//   Q = [[1, 0], [0, 0]]      # n x n, symmetric positive semidefinite
//   R = [[0.1]]               # m x m, symmetric positive definite
//   F = [[0, 0], [0, 0]]      # n x n, symmetric positive semidefinite (terminal weight)
//   taus = [0, 0.5, 1.0]      # times to go, s, >= 0
#include <toml++/toml.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "rispa/config/includes.hpp"
#include "rispa/config/section_reader.hpp"
#include "rispa/control/continuous_riccati.hpp"

namespace rispa::design {
namespace {

constexpr Eigen::Index kMaxStates = 8;
constexpr Eigen::Index kMaxInputs = 4;

struct ProblemError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::optional<double> as_number(const toml::node& node) {
  if (const auto* f = node.as_floating_point()) return f->get();
  if (const auto* i = node.as_integer()) return static_cast<double>(i->get());
  return std::nullopt;
}

Eigen::MatrixXd read_matrix(const toml::table& root, const std::string& file, const char* key) {
  const toml::node* node = root.get(key);
  auto fail = [&](const std::string& what) -> ProblemError {
    const auto line = node != nullptr ? static_cast<long>(node->source().begin.line) : 0L;
    // Braces, not the `return {...}` clang-tidy suggests: the inherited constructor is explicit.
    return ProblemError{file + ":" + std::to_string(line) + ": " + key + ": " + what};
  };
  if (node == nullptr) throw fail("required matrix is missing");
  const auto* rows = node->as_array();
  if (rows == nullptr || rows->empty())
    throw fail("expected a non-empty array of rows, e.g. [[1, 0], [0, 1]]");
  std::size_t cols = 0;
  for (std::size_t i = 0; i < rows->size(); ++i) {
    const auto* row = rows->get(i)->as_array();
    if (row == nullptr || row->empty())
      throw fail("row " + std::to_string(i + 1) + " is not a non-empty array");
    if (i == 0) cols = row->size();
    if (row->size() != cols)
      throw fail("row " + std::to_string(i + 1) + " has " + std::to_string(row->size()) +
                 " entries, row 1 has " + std::to_string(cols));
  }
  Eigen::MatrixXd m(static_cast<Eigen::Index>(rows->size()), static_cast<Eigen::Index>(cols));
  for (std::size_t i = 0; i < rows->size(); ++i) {
    const auto* row = rows->get(i)->as_array();
    for (std::size_t j = 0; j < cols; ++j) {
      const auto value = as_number(*row->get(j));
      if (!value)
        throw fail("entry (" + std::to_string(i + 1) + ", " + std::to_string(j + 1) + ") is not a number");
      if (!std::isfinite(*value))
        throw fail("entry (" + std::to_string(i + 1) + ", " + std::to_string(j + 1) + ") is NaN or infinite");
      m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = *value;
    }
  }
  return m;
}

// Its own function: performance-inefficient-string-concatenation flags any `a + b + c` in a loop, even
// in a throw that runs once.
ProblemError unknown_key(const std::string& path, const toml::node& node, const std::string& key) {
  return ProblemError{path + ":" + std::to_string(node.source().begin.line) + ": unknown key '" + key + "'"};
}

int run(const std::string& path) {
  try {
    const toml::table root = config::parse_file_with_includes(path);
    for (const auto& [key, node] : root) {
      const std::string k(key.str());
      if (k != "A" && k != "B" && k != "Q" && k != "R" && k != "F" && k != "taus")
        throw unknown_key(path, node, k);
    }
    const Eigen::MatrixXd a = read_matrix(root, path, "A");
    const Eigen::MatrixXd b = read_matrix(root, path, "B");
    const Eigen::MatrixXd q = read_matrix(root, path, "Q");
    const Eigen::MatrixXd r = read_matrix(root, path, "R");
    const Eigen::MatrixXd f = read_matrix(root, path, "F");
    const Eigen::Index n = a.rows(), m = b.cols();
    if (a.cols() != n)
      throw ProblemError(path + ": A is " + std::to_string(n) + " x " + std::to_string(a.cols()) +
                         ", not square");
    if (n > kMaxStates)
      throw ProblemError(path + ": A is " + std::to_string(n) + " x " + std::to_string(n) +
                         ", at most 8 states");
    if (b.rows() != n)
      throw ProblemError(path + ": B has " + std::to_string(b.rows()) + " rows, A has " + std::to_string(n));
    if (m > kMaxInputs)
      throw ProblemError(path + ": B has " + std::to_string(m) + " columns, at most 4 inputs");
    if (q.rows() != n || q.cols() != n)
      throw ProblemError(path + ": Q must be " + std::to_string(n) + " x " + std::to_string(n));
    if (f.rows() != n || f.cols() != n)
      throw ProblemError(path + ": F must be " + std::to_string(n) + " x " + std::to_string(n));
    if (r.rows() != m || r.cols() != m)
      throw ProblemError(path + ": R must be " + std::to_string(m) + " x " + std::to_string(m));

    config::SectionReader reader(root, path, "");
    std::vector<double> taus = reader.number_array("taus", -1e300, 1e300);
    for (std::size_t i = 0; i < taus.size(); ++i) {
      if (taus[i] < 0.0)
        throw ProblemError(path + ":" + std::to_string(reader.line_of("taus")) + ": taus: element " +
                           std::to_string(i + 1) + " is negative (" + std::to_string(taus[i]) +
                           "): times to go are >= 0");
    }
    const auto dre = control::ContinuousDre::create(a, b, q, r, f);
    if (!dre.ok()) throw ProblemError(path + ": " + control::describe(dre.status));

    std::string line = "tau";
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j)
        line += ",P_" + std::to_string(i + 1) + "_" + std::to_string(j + 1);
    std::cout << line << '\n';
    std::array<char, 40> buffer{};
    for (double tau : taus) {
      const Eigen::MatrixXd p = dre.value.p(tau);
      if (!p.allFinite()) throw ProblemError(path + ": P(" + std::to_string(tau) + ") is not finite");
      std::snprintf(buffer.data(), buffer.size(), "%.17g", tau);
      line = buffer.data();
      for (Eigen::Index i = 0; i < n; ++i)
        for (Eigen::Index j = 0; j < n; ++j) {
          std::snprintf(buffer.data(), buffer.size(), ",%.17g", p(i, j));
          line += buffer.data();
        }
      std::cout << line << '\n';
    }
    std::cout.flush();
    return 0;
  } catch (const config::ConfigError& error) {
    std::cerr << "rispa-design riccati: " << error.what() << '\n';
  } catch (const ProblemError& error) {
    std::cerr << "rispa-design riccati: " << error.what() << '\n';
  }
  return 2;
}

}  // namespace

void register_riccati_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("riccati", "finite-horizon Riccati solution P(tau) of PROBLEM.toml as CSV");
  auto path = std::make_shared<std::string>();
  cmd->add_option("PROBLEM.toml", *path, "A, B, Q, R, F (arrays of rows) and taus (times to go, s)")
      ->required();
  cmd->callback([path, &exit_code] { exit_code = run(*path); });
}

}  // namespace rispa::design
