#include "rispa/daemon/program_request.hpp"

#include <cstdint>

#include "rispa/config/section_reader.hpp"
#include "rispa/daemon/section_parsers.hpp"

namespace rispa::daemon {
namespace {

// Integers that fit TOML's int64 stay integers; a larger unsigned one (up to 2^64 - 1) becomes a
// floating-point number, so the range check reports it as the large number it is, not wrapped to -1.
bool fits_int64(const nlohmann::json& value) {
  return value.is_number_integer() &&
         (!value.is_number_unsigned() || value.get<uint64_t>() <= static_cast<uint64_t>(INT64_MAX));
}

void insert(toml::table& table, const std::string& key, const nlohmann::json& value,
            const std::string& source);

toml::array to_array(const std::string& key, const nlohmann::json& values, const std::string& source) {
  toml::array array;
  for (const auto& element : values) {
    if (fits_int64(element)) {
      array.push_back(element.get<int64_t>());
    } else if (element.is_number()) {
      array.push_back(element.get<double>());
    } else if (element.is_boolean()) {
      array.push_back(element.get<bool>());
    } else if (element.is_string()) {
      array.push_back(element.get<std::string>());
    } else {
      throw config::ConfigError(source, 1, "program." + key, "arrays hold numbers, booleans or strings");
    }
  }
  return array;
}

void insert(toml::table& table, const std::string& key, const nlohmann::json& value,
            const std::string& source) {
  if (fits_int64(value)) {
    table.insert(key, value.get<int64_t>());
  } else if (value.is_number()) {
    table.insert(key, value.get<double>());
  } else if (value.is_boolean()) {
    table.insert(key, value.get<bool>());
  } else if (value.is_string()) {
    table.insert(key, value.get<std::string>());
  } else if (value.is_array()) {
    table.insert(key, to_array(key, value, source));
  } else {
    throw config::ConfigError(source, 1, "program." + key, "expected a number, boolean, string or array");
  }
}

}  // namespace

ProgramSpec program_spec_from_json(const nlohmann::json& request, std::size_t hcs_count,
                                   const std::string& source) {
  if (!request.is_object()) throw config::ConfigError(source, 1, "program", "expected a JSON object");
  toml::table table;
  for (const auto& [key, value] : request.items()) {
    if (key != "cmd") insert(table, key, value, source);
  }
  config::SectionReader section(table, source, "program");
  ProgramSpec spec = parse_program_spec(section, hcs_count);
  section.reject_unknown_keys();
  return spec;
}

}  // namespace rispa::daemon
