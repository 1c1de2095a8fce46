#pragma once
// A rispad telemetry CSV read for offline analysis (firmware/rispad/README.md, "Telemetry"): the header's
// `# key = value` lines and the numeric columns asked for, row by row. Errors name the file and line.

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace rispa::design {

class TelemetryTable {
 public:
  // Reads `path`, keeping the columns named in `numeric` (as numbers) and `text` (as written). Throws
  // std::runtime_error naming the file (and line) when it cannot be read, is compressed, lacks a column or
  // holds a value that is not a number.
  TelemetryTable(const std::string& path, const std::vector<std::string>& numeric,
                 const std::vector<std::string>& text);

  [[nodiscard]] std::size_t rows() const noexcept { return rows_; }
  // A header entry's value with a TOML string's quotes removed; nullopt if absent.
  [[nodiscard]] std::optional<std::string> header(const std::string& key) const;
  [[nodiscard]] std::optional<double> header_number(const std::string& key) const;
  [[nodiscard]] const std::vector<double>& numbers(const std::string& column) const {
    return numbers_.at(column);
  }
  [[nodiscard]] const std::vector<std::string>& texts(const std::string& column) const {
    return texts_.at(column);
  }
  [[nodiscard]] bool has_column(const std::string& column) const { return columns_.contains(column); }

 private:
  std::map<std::string, std::string> header_;
  std::map<std::string, std::size_t> columns_;
  std::map<std::string, std::vector<double>> numbers_;
  std::map<std::string, std::vector<std::string>> texts_;
  std::size_t rows_ = 0;
};

}  // namespace rispa::design
