#include "rispa/config/section_reader.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "rispa/config/bounded_text.hpp"
#include "rispa/config/toml_text.hpp"

namespace rispa::config {
namespace {

int64_t line_of_node(const toml::node& node) { return static_cast<int64_t>(node.source().begin.line); }

// The file a value came from (an included file's values keep theirs), else the reader's file.
const std::string& file_of_node(const toml::node& node, const std::string& fallback) {
  return node.source().path && !node.source().path->empty() ? *node.source().path : fallback;
}

std::string format_location(const std::string& file, int64_t line, const std::string& key,
                            const std::string& msg) {
  std::ostringstream out;
  // A key or a file name from a socket request can be as long as the request: quoted bounded.
  out << bounded(file, kMaxQuotedPathBytes) << ':' << line << ": ";
  if (!key.empty()) out << "key '" << bounded(key) << "': ";
  out << msg;
  return out.str();
}

std::string describe_range(double min, double max) {
  std::ostringstream out;
  out << "[" << min << ", " << max << "]";
  return out.str();
}

}  // namespace

std::string format_number(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

ConfigError::ConfigError(std::string file, int64_t line, std::string key, const std::string& message)
    : std::runtime_error(format_location(file, line, key, message)),
      file_(std::move(file)),
      line_(line),
      key_(std::move(key)),
      message_(message) {}

toml::table parse_string(std::string_view text, const std::string& source_name) {
  check_toml_text(text, source_name);
  try {
    return toml::parse(text, source_name);
  } catch (const toml::parse_error& error) {
    throw ConfigError(source_name, static_cast<int64_t>(error.source().begin.line), "",
                      "TOML syntax error: " + std::string(error.description()));
  }
}

toml::table parse_file(const std::string& path) {
  // A regular file is read here so that its text is checked like any other; toml++ reports the rest
  // (missing, unreadable, a directory) as before.
  if (std::error_code ignored; std::filesystem::is_regular_file(path, ignored)) {
    std::ifstream in(path, std::ios::binary);
    std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    if (in && !in.bad()) return parse_string(text, path);
  }
  try {
    return toml::parse_file(path);
  } catch (const toml::parse_error& error) {
    const auto line = static_cast<int64_t>(error.source().begin.line);
    const std::string description(error.description());
    // toml++ reports an unreadable file as a parse error at line 0.
    throw ConfigError(path, line, "",
                      line == 0 ? "cannot read file: " + description : "TOML syntax error: " + description);
  }
}

SectionReader::SectionReader(const toml::table& table, const std::string& file, std::string path)
    : table_(&table),
      file_(file_of_node(table, file)),
      path_(std::move(path)),
      consumed_(std::make_shared<std::set<std::string, std::less<>>>()) {}

bool SectionReader::has(std::string_view key) const { return table_->contains(key); }

std::string SectionReader::key_path(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

int64_t SectionReader::line() const noexcept { return line_of_node(*table_); }

int64_t SectionReader::line_of(std::string_view key) const {
  const toml::node* node = table_->get(key);
  return node != nullptr ? line_of_node(*node) : line();
}

void SectionReader::fail(std::string_view key, const std::string& message) const {
  const toml::node* node = table_->get(key);
  throw ConfigError(node != nullptr ? file_of_node(*node, file_) : file_, line_of(key), key_path(key),
                    message);
}

const toml::node* SectionReader::find(std::string_view key) {
  consumed_->emplace(key);
  return table_->get(key);
}

const toml::node& SectionReader::require(std::string_view key) {
  const toml::node* node = find(key);
  if (node == nullptr) {
    throw ConfigError(file_, line(), key_path(key), "required key is missing");
  }
  return *node;
}

double SectionReader::number(std::string_view key, double min, double max) {
  const toml::node& node = require(key);
  std::optional<double> value;
  if (const auto* f = node.as_floating_point()) value = f->get();
  if (const auto* i = node.as_integer()) value = static_cast<double>(i->get());
  if (!value) fail(key, "expected a number");
  if (!std::isfinite(*value)) fail(key, "must be finite");
  if (*value < min || *value > max) {
    std::ostringstream msg;
    msg << "value " << *value << " is out of range " << describe_range(min, max);
    fail(key, msg.str());
  }
  return *value;
}

double SectionReader::number_or(std::string_view key, double fallback, double min, double max) {
  return has(key) ? number(key, min, max) : (find(key), fallback);
}

int64_t SectionReader::integer(std::string_view key, int64_t min, int64_t max) {
  const toml::node& node = require(key);
  const auto* i = node.as_integer();
  if (i == nullptr) fail(key, "expected an integer");
  const int64_t value = i->get();
  if (value < min || value > max) {
    fail(key, "value " + std::to_string(value) + " is out of range [" + std::to_string(min) + ", " +
                  std::to_string(max) + "]");
  }
  return value;
}

int64_t SectionReader::integer_or(std::string_view key, int64_t fallback, int64_t min, int64_t max) {
  return has(key) ? integer(key, min, max) : (find(key), fallback);
}

bool SectionReader::boolean_or(std::string_view key, bool fallback) {
  if (!has(key)) return (find(key), fallback);
  const auto* b = require(key).as_boolean();
  if (b == nullptr) fail(key, "expected true or false");
  return b->get();
}

std::string SectionReader::string(std::string_view key) {
  const auto* s = require(key).as_string();
  if (s == nullptr) fail(key, "expected a string");
  return s->get();
}

std::string SectionReader::string_or(std::string_view key, std::string fallback) {
  return has(key) ? string(key) : (find(key), std::move(fallback));
}

std::string SectionReader::choice_or(std::string_view key, std::string fallback,
                                     const std::vector<std::string>& choices) {
  std::string value = string_or(key, std::move(fallback));
  for (const auto& choice : choices) {
    if (choice == value) return value;
  }
  std::string allowed;
  for (const auto& choice : choices) allowed += (allowed.empty() ? "" : ", ") + choice;
  fail(key, "'" + bounded(value) + "' is not one of: " + allowed);
}

std::vector<double> SectionReader::number_array(std::string_view key, double min, double max) {
  const toml::node& node = require(key);
  const auto* array = node.as_array();
  if (array == nullptr) fail(key, "expected an array of numbers");
  std::vector<double> values;
  values.reserve(array->size());
  for (std::size_t i = 0; i < array->size(); ++i) {
    const toml::node& element = *array->get(i);
    std::optional<double> value;
    if (const auto* f = element.as_floating_point()) value = f->get();
    if (const auto* n = element.as_integer()) value = static_cast<double>(n->get());
    const std::string where = "element " + std::to_string(i + 1);
    if (!value) fail(key, where + ": expected a number");
    if (!std::isfinite(*value)) fail(key, where + ": must be finite");
    if (*value < min || *value > max) {
      std::ostringstream msg;
      msg << where << ": value " << *value << " is out of range " << describe_range(min, max);
      fail(key, msg.str());
    }
    values.push_back(*value);
  }
  return values;
}

std::vector<double> SectionReader::number_or_array(std::string_view key, double min, double max) {
  if (require(key).as_array() != nullptr) return number_array(key, min, max);
  return {number(key, min, max)};
}

std::optional<std::vector<double>> SectionReader::number_array_if(std::string_view key, double min,
                                                                  double max) {
  if (!has(key)) return (find(key), std::nullopt);
  return number_array(key, min, max);
}

std::optional<SectionReader> SectionReader::table_if(std::string_view key) {
  const toml::node* node = find(key);
  if (node == nullptr) return std::nullopt;
  const auto* sub = node->as_table();
  if (sub == nullptr) fail(key, "expected a table");
  return SectionReader(*sub, file_, key_path(key));
}

SectionReader SectionReader::table(std::string_view key) {
  auto sub = table_if(key);
  if (!sub) throw ConfigError(file_, line(), key_path(key), "required section is missing");
  return *std::move(sub);
}

std::vector<SectionReader> SectionReader::table_array(std::string_view key) {
  std::vector<SectionReader> tables;
  const toml::node* node = find(key);
  if (node == nullptr) return tables;
  const auto* array = node->as_array();
  if (array == nullptr) fail(key, "expected an array of tables ([[" + key_path(key) + "]])");
  for (std::size_t i = 0; i < array->size(); ++i) {
    const auto* sub = array->get(i)->as_table();
    if (sub == nullptr) fail(key, "element " + std::to_string(i + 1) + " is not a table");
    tables.emplace_back(*sub, file_, key_path(key) + "[" + std::to_string(i + 1) + "]");
  }
  return tables;
}

void SectionReader::reject_unknown_keys() const {
  for (const auto& [key, node] : *table_) {
    if (!consumed_->contains(key.str())) {
      throw ConfigError(file_of_node(node, file_), line_of_node(node), key_path(key.str()), "unknown key");
    }
  }
}

}  // namespace rispa::config
