#pragma once
// Strict reading of one TOML table: every key must be known, of the right type and in range.
// Errors name the file, the line and the dotted key, and are thrown as ConfigError (configuration
// is read before the loop is armed; nothing here runs on the control thread).
//
// It lives in the base library (model/) so that every layer parsing its own section shares one
// mechanism: model/ reads [model] and [plant], control/ its weights, firmware/ the rest.

#include <toml++/toml.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace rispa::config {

class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string file, int64_t line, std::string key, const std::string& message);
  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  [[nodiscard]] int64_t line() const noexcept { return line_; }
  [[nodiscard]] const std::string& key() const noexcept { return key_; }
  // What is wrong, without the location.
  [[nodiscard]] const std::string& message() const noexcept { return message_; }

 private:
  std::string file_;
  int64_t line_;
  std::string key_;
  std::string message_;
};

// Parses a whole file; a syntax error becomes a ConfigError with the parser's line.
toml::table parse_file(const std::string& path);
toml::table parse_string(std::string_view text, const std::string& source_name);

// A number as the configuration's error messages show it: up to six significant digits ("0.25", "1e+06").
std::string format_number(double value);

class SectionReader {
 public:
  // `table` must outlive the reader. `path` is the dotted key of the table ("" for the root).
  SectionReader(const toml::table& table, const std::string& file, std::string path);

  [[nodiscard]] bool has(std::string_view key) const;
  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  [[nodiscard]] std::string key_path(std::string_view key) const;
  [[nodiscard]] int64_t line() const noexcept;
  [[nodiscard]] int64_t line_of(std::string_view key) const;

  // Required values (missing key is an error) and optional ones (default when absent).
  double number(std::string_view key, double min, double max);
  double number_or(std::string_view key, double fallback, double min, double max);
  int64_t integer(std::string_view key, int64_t min, int64_t max);
  int64_t integer_or(std::string_view key, int64_t fallback, int64_t min, int64_t max);
  bool boolean_or(std::string_view key, bool fallback);
  std::string string(std::string_view key);
  std::string string_or(std::string_view key, std::string fallback);
  // One of `choices`, by name.
  std::string choice_or(std::string_view key, std::string fallback, const std::vector<std::string>& choices);
  std::vector<double> number_array(std::string_view key, double min, double max);
  std::optional<std::vector<double>> number_array_if(std::string_view key, double min, double max);
  // A number or an array of numbers (one value per channel, or one for all: the caller broadcasts).
  std::vector<double> number_or_array(std::string_view key, double min, double max);

  // Sub-tables and arrays of tables.
  [[nodiscard]] std::optional<SectionReader> table_if(std::string_view key);
  SectionReader table(std::string_view key);
  std::vector<SectionReader> table_array(std::string_view key);

  // Throws for the first key that no accessor asked for. Call after reading a section.
  void reject_unknown_keys() const;
  [[noreturn]] void fail(std::string_view key, const std::string& message) const;

 private:
  const toml::node* find(std::string_view key);
  const toml::node& require(std::string_view key);

  const toml::table* table_;
  std::string file_;
  std::string path_;
  std::shared_ptr<std::set<std::string, std::less<>>> consumed_;
};

}  // namespace rispa::config
