#include "rispa/config/toml_text.hpp"

#include <cstdint>
#include <cstdio>
#include <optional>

#include "rispa/config/section_reader.hpp"

namespace rispa::config {
namespace {

// The code points toml++ 3.3.0's is_non_ascii_horizontal_whitespace() does not cover: it splits U+00A0..U+FEFF
// into 64 blocks of 0x3FA, and for blocks 0, 11 and 63 (bits clear in its mask, no case in its switch) every
// code point but the whitespace ones (U+00A0, U+3000, U+FEFF) falls into TOML_UNREACHABLE.
struct Range {
  char32_t first;
  char32_t last;
};
constexpr Range kMishandled[] = {{0x00A1, 0x0499}, {0x2C5E, 0x2FFF}, {0x3001, 0x3057}, {0xFB26, 0xFEFE}};

bool mishandled(char32_t code) {
  for (const Range& range : kMishandled) {
    if (code >= range.first && code <= range.last) return true;
  }
  return false;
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
  if ((lead & 0xE0) == 0xC0) { length = 2; code = lead & 0x1Fu; minimum = 0x80; }
  else if ((lead & 0xF0) == 0xE0) { length = 3; code = lead & 0x0Fu; minimum = 0x800; }
  else if ((lead & 0xF8) == 0xF0) { length = 4; code = lead & 0x07u; minimum = 0x10000; }
  else return std::nullopt;
  if (i + length > text.size()) return std::nullopt;
  for (std::size_t k = 1; k < length; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return std::nullopt;
    code = (code << 6) | (byte(i + k) & 0x3Fu);
  }
  if (code < minimum || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF)) return std::nullopt;
  return std::pair{code, length};
}

}  // namespace

void check_toml_text(std::string_view text, const std::string& source_name) {
  int64_t line = 1;
  for (std::size_t i = 0; i < text.size();) {
    const auto decoded = decode(text, i);
    if (!decoded) throw ConfigError(source_name, line, "", "not valid UTF-8 (TOML files must be)");
    const auto [code, length] = *decoded;
    if (mishandled(code)) {
      char name[16];
      std::snprintf(name, sizeof(name), "U+%04X", static_cast<unsigned>(code));
      throw ConfigError(source_name, line, "",
                        std::string("character ") + name + " is not supported (toml++ 3.3.0 mishandles U+00A1..U+0499, U+2C5E..U+3057, U+FB26..U+FEFE)");
    }
    if (code == U'\n') ++line;
    i += length;
  }
}

}  // namespace rispa::config
