#pragma once
// Reads a rispad telemetry CSV (comment lines "# key = value", the column names, rows) for the end-to-end
// checks.

#include <cmath>
#include <cstddef>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace rispa::testing {

class TelemetryCsv {
 public:
  explicit TelemetryCsv(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot open " + path);
    std::string line;
    while (std::getline(in, line) && line.rfind('#', 0) == 0) {
      const std::size_t equals = line.find(" = ");
      if (equals != std::string::npos) comments_[line.substr(2, equals - 2)] = line.substr(equals + 3);
    }
    std::stringstream header(line);
    std::string name;
    while (std::getline(header, name, ',')) columns_[name] = columns_.size();
    while (std::getline(in, line)) {
      std::vector<std::string> fields;
      std::stringstream row(line);
      std::string field;
      while (std::getline(row, field, ',')) fields.push_back(field);
      if (line.back() == ',') fields.emplace_back();
      rows_.push_back(std::move(fields));
    }
  }

  [[nodiscard]] std::size_t size() const noexcept { return rows_.size(); }
  // The header's "# key = value" entries (values as written: strings keep their quotes).
  [[nodiscard]] const std::map<std::string, std::string>& comments() const noexcept { return comments_; }
  [[nodiscard]] bool has(const std::string& column) const { return columns_.count(column) != 0; }
  [[nodiscard]] const std::string& text(std::size_t row, const std::string& column) const {
    return rows_.at(row).at(columns_.at(column));
  }
  [[nodiscard]] double number(std::size_t row, const std::string& column) const {
    return std::stod(text(row, column));
  }

 private:
  std::map<std::string, std::string> comments_;
  std::map<std::string, std::size_t> columns_;
  std::vector<std::vector<std::string>> rows_;
};

// Per-HCS RMSE of true - reference over the running rows with program_t >= from_s; `reference` is "ref" (what
// the controller tracks) or "ref_requested" (the program's reference).
inline std::vector<double> tracking_rmse(const TelemetryCsv& csv, std::size_t hcs_count, double from_s,
                                         const std::string& reference = "ref") {
  std::vector<double> sum(hcs_count, 0.0);
  std::size_t n = 0;
  for (std::size_t row = 0; row < csv.size(); ++row) {
    if (csv.text(row, "state") != "running" || csv.number(row, "program_t") < from_s) continue;
    ++n;
    for (std::size_t i = 0; i < hcs_count; ++i) {
      const std::string k = std::to_string(i + 1);
      const double e = csv.number(row, "true" + k) - csv.number(row, reference + k);
      sum[i] += e * e;
    }
  }
  for (double& s : sum)
    s = n > 0 ? std::sqrt(s / static_cast<double>(n)) : std::numeric_limits<double>::infinity();
  return sum;
}

}  // namespace rispa::testing
