#include "telemetry_table.hpp"

#include <charconv>
#include <fstream>
#include <stdexcept>

namespace rispa::design {
namespace {

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  for (std::size_t comma = line.find(','); comma != std::string_view::npos; comma = line.find(',', start)) {
    fields.push_back(line.substr(start, comma - start));
    start = comma + 1;
  }
  fields.push_back(line.substr(start));
  return fields;
}

std::optional<double> parse_number(std::string_view text) {
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

}  // namespace

TelemetryTable::TelemetryTable(const std::string& path, const std::vector<std::string>& numeric,
                               const std::vector<std::string>& text) {
  if (path.ends_with(".zst"))
    throw std::runtime_error(path + ": compressed telemetry; decompress it first (zstd -d)");
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open it");
  std::string line;
  std::size_t line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.starts_with('#')) break;
    const std::size_t equals = line.find(" = ");
    if (equals != std::string::npos && equals > 2)
      header_[line.substr(2, equals - 2)] = line.substr(equals + 3);
  }
  const std::vector<std::string_view> names = split(line);
  for (std::size_t i = 0; i < names.size(); ++i) columns_[std::string(names[i])] = i;
  const auto index_of = [&](const std::string& column) {
    const auto found = columns_.find(column);
    if (found == columns_.end())
      throw std::runtime_error(path + ":" + std::to_string(line_number) + ": no column \"" +
                               column.substr(0, 40) + "\"");
    return found->second;
  };
  std::vector<std::pair<std::size_t, std::vector<double>*>> wanted_numbers;
  wanted_numbers.reserve(numeric.size());
  for (const std::string& column : numeric) wanted_numbers.emplace_back(index_of(column), &numbers_[column]);
  std::vector<std::pair<std::size_t, std::vector<std::string>*>> wanted_texts;
  wanted_texts.reserve(text.size());
  for (const std::string& column : text) wanted_texts.emplace_back(index_of(column), &texts_[column]);
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty() || line.starts_with('#')) continue;
    const std::vector<std::string_view> fields = split(line);
    const auto field = [&](std::size_t index) {
      if (index >= fields.size())
        throw std::runtime_error(path + ":" + std::to_string(line_number) + ": the row has " +
                                 std::to_string(fields.size()) + " fields, fewer than the header's columns");
      return fields[index];
    };
    for (auto& [index, values] : wanted_numbers) {
      const std::optional<double> value = parse_number(field(index));
      if (!value)
        throw std::runtime_error(path + ":" + std::to_string(line_number) + ": column " +
                                 std::to_string(index + 1) + " is not a number");
      values->push_back(*value);
    }
    for (auto& [index, values] : wanted_texts) values->emplace_back(field(index));
    ++rows_;
  }
}

std::optional<std::string> TelemetryTable::header(const std::string& key) const {
  const auto found = header_.find(key);
  if (found == header_.end()) return std::nullopt;
  const std::string& value = found->second;
  if (value.size() >= 2 && value.front() == '"' && value.back() == '"')
    return value.substr(1, value.size() - 2);
  return value;
}

std::optional<double> TelemetryTable::header_number(const std::string& key) const {
  const std::optional<std::string> value = header(key);
  return value ? parse_number(*value) : std::nullopt;
}

}  // namespace rispa::design
