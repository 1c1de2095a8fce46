#include "rispa/config/toml_text.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <optional>

#include "rispa/config/section_reader.hpp"

namespace rispa::config {
namespace {

// The code points toml++ 3.3.0's is_non_ascii_horizontal_whitespace() does not cover: it splits
// U+00A0..U+FEFF into 64 blocks of 0x3FA, and for blocks 0, 11 and 63 (bits clear in its mask, no case in its
// switch) every code point but the whitespace ones (U+00A0, U+3000, U+FEFF) falls into TOML_UNREACHABLE.
struct Range {
  char32_t first;
  char32_t last;
};
constexpr std::array<Range, 4> kMishandled{
    {{0x00A1, 0x0499}, {0x2C5E, 0x2FFF}, {0x3001, 0x3057}, {0xFB26, 0xFEFE}}};

bool mishandled(char32_t code) {
  return std::ranges::any_of(
      kMishandled, [code](const Range& range) { return code >= range.first && code <= range.last; });
}

// The code point starting at text[i] and its length, or nullopt for an invalid sequence (overlong,
// surrogate, above U+10FFFF, truncated).
std::optional<std::pair<char32_t, std::size_t>> decode(std::string_view text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char lead = byte(i);
  std::size_t length = 0;
  char32_t code = 0;
  char32_t minimum = 0;
  if (lead < 0x80) return std::pair{char32_t{lead}, std::size_t{1}};
  if ((lead & 0xE0) == 0xC0) {
    length = 2;
    code = lead & 0x1Fu;
    minimum = 0x80;
  } else if ((lead & 0xF0) == 0xE0) {
    length = 3;
    code = lead & 0x0Fu;
    minimum = 0x800;
  } else if ((lead & 0xF8) == 0xF0) {
    length = 4;
    code = lead & 0x07u;
    minimum = 0x10000;
  } else
    return std::nullopt;
  if (i + length > text.size()) return std::nullopt;
  for (std::size_t k = 1; k < length; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return std::nullopt;
    code = (code << 6) | (byte(i + k) & 0x3Fu);
  }
  if (code < minimum || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF)) return std::nullopt;
  return std::pair{code, length};
}

bool bare_key_start(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
}

// toml++ 3.3.0 parses a table header's key without checking its first character (parse_table_header calls
// parse_key, which assumes a bare-key character or a quote: TOML_ASSERT_ASSUME, an assertion without NDEBUG
// and
// __builtin_assume, undefined behaviour, with clang and NDEBUG). Found by fuzz_config on "[# ...": so a
// header that does not start with a key is refused here. The scan follows TOML's lexical structure only as
// far as needed to know where a statement starts: strings (basic, literal, multi-line) and comments are
// skipped, and brackets inside values are tracked, so "[" on a continuation line of an array value is not a
// header.
// The same scan refuses a '}' whose innermost open bracket is an array's '[': toml++ 3.3.0's parse_array
// calls parse_value on it, which assumes it does not start at a value terminator (TOML_ASSERT_ASSUME again;
// found by fuzz_config on "c=[}"). A '}' can only close an inline table, so there it is always a syntax
// error.
class StructureScanner {
 public:
  StructureScanner(std::string_view text, const std::string& source_name)
      : text_(text), source_name_(source_name) {}

  void run() {
    while (i_ < text_.size()) {
      const char c = text_[i_];
      if (c == '\n') {
        ++line_;
        ++i_;
        if (open_.empty()) at_statement_start_ = true;
      } else if (c == ' ' || c == '\t' || c == '\r') {
        ++i_;
      } else if (c == '#') {
        skip_to_end_of_line();
      } else if (c == '"' || c == '\'') {
        at_statement_start_ = false;
        skip_string(c);
      } else if (c == '[' && at_statement_start_ && open_.empty()) {
        check_header();
        skip_to_end_of_line();
      } else {
        at_statement_start_ = false;
        if (c == '}' && !open_.empty() && open_.back() == '[') {
          throw ConfigError(source_name_, line_, "", "'}' inside an array: expected a value, ',' or ']'");
        }
        if (c == '[' || c == '{') open_.push_back(c);
        if ((c == ']' || c == '}') && !open_.empty()) open_.pop_back();
        ++i_;
      }
    }
  }

 private:
  void check_header() {
    std::size_t k = i_ + 1;
    const auto skip_blanks = [&] {
      while (k < text_.size() && (text_[k] == ' ' || text_[k] == '\t')) ++k;
    };
    skip_blanks();
    if (k < text_.size() && text_[k] == '[') {
      ++k;
      skip_blanks();
    }
    if (k >= text_.size()) return;  // toml++ reports the end of file itself
    const char c = text_[k];
    if (bare_key_start(c) || c == '"' || c == '\'' || c == ']') return;
    const bool printable = c > ' ' && c < 0x7f;
    throw ConfigError(
        source_name_, line_, "",
        std::string("a table header must start with a key (bare or quoted), saw ") +
            (printable ? std::string("'") + c + "'" : std::string("a non-printable or non-ASCII character")));
  }

  void skip_to_end_of_line() {
    while (i_ < text_.size() && text_[i_] != '\n') ++i_;
  }

  void skip_string(char quote) {
    const bool multi_line = text_.compare(i_, 3, std::string(3, quote)) == 0;
    i_ += multi_line ? 3 : 1;
    while (i_ < text_.size()) {
      const char c = text_[i_];
      if (c == '\\' && quote == '"') {
        if (i_ + 1 < text_.size() && text_[i_ + 1] == '\n') ++line_;
        i_ += 2;
        continue;
      }
      if (c == '\n') {
        if (!multi_line) return;  // an unterminated string: toml++ reports it
        ++line_;
      }
      if (c == quote && (!multi_line || text_.compare(i_, 3, std::string(3, quote)) == 0)) {
        i_ += multi_line ? 3 : 1;
        while (multi_line && i_ < text_.size() && text_[i_] == quote)
          ++i_;  // up to two quotes end the content
        return;
      }
      ++i_;
    }
  }

  std::string_view text_;
  const std::string& source_name_;
  std::size_t i_ = 0;
  std::int64_t line_ = 1;
  std::string open_;  // the value brackets open here, innermost last: '[' an array, '{' an inline table
  bool at_statement_start_ = true;
};

}  // namespace

void check_toml_text(std::string_view text, const std::string& source_name) {
  int64_t line = 1;
  for (std::size_t i = 0; i < text.size();) {
    const auto decoded = decode(text, i);
    if (!decoded) throw ConfigError(source_name, line, "", "not valid UTF-8 (TOML files must be)");
    const auto [code, length] = *decoded;
    if (mishandled(code)) {
      std::array<char, 16> name{};
      std::snprintf(name.data(), name.size(), "U+%04X", static_cast<unsigned>(code));
      throw ConfigError(
          source_name, line, "",
          std::string("character ") + name.data() +
              " is not supported (toml++ 3.3.0 mishandles U+00A1..U+0499, U+2C5E..U+3057, U+FB26..U+FEFE)");
    }
    if (code == U'\n') ++line;
    i += length;
  }
  StructureScanner(text, source_name).run();
}

}  // namespace rispa::config
