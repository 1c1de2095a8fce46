// Text edits of a configuration file that keep the user's comments and layout (includes.hpp).
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "rispa/config/bounded_text.hpp"
#include "rispa/config/includes.hpp"
#include "rispa/config/section_reader.hpp"

namespace rispa::config {
namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path, 0, "", "cannot read the file");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Replaces the file by `text` after checking that it parses.
void replace_file(const std::string& path, const std::string& text) {
  (void)parse_string(text, path);
  write_file_atomically(path, text);
}

// Byte offset of the start of each line (1-based lines: starts[line - 1]).
std::vector<std::size_t> line_starts(const std::string& text) {
  std::vector<std::size_t> starts{0};
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '\n') starts.push_back(i + 1);
  }
  return starts;
}

std::size_t offset_of(const std::vector<std::size_t>& starts, const toml::source_position& at) {
  return starts.at(at.line - 1) + (at.column - 1);
}

// From the '[' of an array value at `open`: the offset of its closing ']' (strings and comments skipped).
std::size_t closing_bracket(const std::string& text, std::size_t open, const std::string& path) {
  int depth = 0;
  for (std::size_t i = open; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '#') {
      i = text.find('\n', i);
      if (i == std::string::npos) break;
    } else if (c == '"' || c == '\'') {
      const bool triple = text.compare(i, 3, std::string(3, c)) == 0;
      const std::string quote = triple ? std::string(3, c) : std::string(1, c);
      std::size_t j = i + quote.size();
      while (j < text.size() && text.compare(j, quote.size(), quote) != 0)
        j += (c == '"' && text[j] == '\\') ? 2U : 1U;
      i = j + quote.size() - 1;
    } else if (c == '[') {
      ++depth;
    } else if (c == ']' && --depth == 0) {
      return i;
    }
  }
  throw ConfigError(path, 0, "", "cannot find the end of an array");
}

std::string quoted(const std::string& entry) {
  std::string out = "\"";
  for (const char c : entry) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out.flush())
      throw ConfigError(path, 0, "", "cannot write " + bounded(temporary, kMaxQuotedPathBytes));
  }
  std::error_code error;
  if (std::filesystem::exists(path, error))
    std::filesystem::permissions(temporary, std::filesystem::status(path, error).permissions(), error);
  std::filesystem::rename(temporary, path, error);
  if (error) throw ConfigError(path, 0, "", "cannot replace the file: " + error.message());
}

bool add_include(const std::string& config_path, const std::string& entry) {
  std::string text = read_text(config_path);
  const toml::table root = parse_string(text, config_path);
  const std::vector<std::size_t> starts = line_starts(text);
  if (const toml::node* include = root.get("include")) {
    const toml::array* array = include->as_array();
    if (array == nullptr) {
      throw ConfigError(config_path, static_cast<int64_t>(include->source().begin.line), "include",
                        "expected an array of file names");
    }
    for (const toml::node& element : *array) {
      if (element.value<std::string>() == entry) return false;
    }
    const std::size_t open = offset_of(starts, include->source().begin);
    const std::size_t close = closing_bracket(text, open, config_path);
    std::size_t last = close;  // the last character before ']' that is neither blank nor a comment's
    for (std::size_t i = open + 1; i < close; ++i) {
      if (text[i] == '#') {
        i = text.find('\n', i);
      } else if (text[i] != ' ' && text[i] != '\t' && text[i] != '\n' && text[i] != '\r') {
        last = i;
      }
    }
    const bool empty = last == close;
    const bool trailing_comma = !empty && text[last] == ',';
    text.insert(empty ? close : last + 1, (empty ? "" : trailing_comma ? " " : ", ") + quoted(entry));
  } else {
    // A top-level key goes before the first table.
    std::size_t first_table_line = starts.size() + 1;
    for (const auto& [key, node] : root) {
      std::size_t line = node.source().begin.line;
      if (const toml::array* array = node.as_array(); array != nullptr && node.is_array_of_tables()) {
        line = array->empty() ? line : array->get(0)->source().begin.line;
      } else if (!node.is_table()) {
        continue;
      }
      if (line > 0) first_table_line = std::min(first_table_line, line);
    }
    const std::string line = "include = [" + quoted(entry) + "]\n";
    if (first_table_line > starts.size()) {
      if (!text.empty() && text.back() != '\n') text += '\n';
      text += line;
    } else {
      text.insert(starts[first_table_line - 1], line + "\n");
    }
  }
  replace_file(config_path, text);
  return true;
}

int remove_array_table_keys(const std::string& config_path, const std::string& array_name,
                            std::initializer_list<std::string_view> keys, const std::string& moved_to) {
  std::string text = read_text(config_path);
  const toml::table root = parse_string(text, config_path);
  const std::vector<std::size_t> starts = line_starts(text);
  const toml::array* array = root[array_name].as_array();
  if (array == nullptr) return 0;
  struct Span {
    std::size_t from, to;  // byte range of whole lines
  };
  std::vector<Span> spans;
  for (const toml::node& element : *array) {
    const toml::table* table = element.as_table();
    if (table == nullptr) continue;
    for (std::string_view key : keys) {
      const toml::node* node = table->get(key);
      if (node == nullptr) continue;
      const toml::source_position begin = node->source().begin;
      const std::size_t line_start = starts.at(begin.line - 1);
      const std::size_t key_at = text.find_first_not_of(" \t", line_start);
      if (text.compare(key_at, key.size(), key) != 0) {
        throw ConfigError(
            config_path, static_cast<int64_t>(begin.line), array_name + "." + std::string(key),
            "not on a line of its own: move it to " + bounded(moved_to, kMaxQuotedPathBytes) + " by hand");
      }
      std::size_t end = offset_of(starts, begin);
      if (node->is_array()) end = closing_bracket(text, end, config_path);
      const std::size_t line_end = text.find('\n', end);
      spans.push_back({line_start, line_end == std::string::npos ? text.size() : line_end + 1});
    }
  }
  if (spans.empty()) return 0;
  std::sort(spans.begin(), spans.end(), [](const Span& a, const Span& b) { return a.from > b.from; });
  std::ostringstream note;
  note << "# ";
  for (std::string_view key : keys) note << key << (key == *(keys.end() - 1) ? "" : ", ");
  note << ": in " << moved_to << " (auto-generated)\n";
  std::size_t previous_from = std::string::npos;
  for (const Span& span : spans) {
    // One note per table: where its first removed key was.
    const bool adjacent = previous_from != std::string::npos && span.to == previous_from;
    text.erase(span.from, span.to - span.from);
    if (adjacent) text.erase(span.from, note.str().size());
    text.insert(span.from, note.str());
    previous_from = span.from;
  }
  replace_file(config_path, text);
  return static_cast<int>(spans.size());
}

}  // namespace rispa::config
