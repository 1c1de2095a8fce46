#include "rispa/config/toml_text.hpp"

#include <cstdint>
#include <cstdio>
#include <optional>

#include "rispa/config/section_reader.hpp"

namespace rispa::config {
namespace {

// The range toml++ 3.3.0's is_non_ascii_horizontal_whitespace() does not cover (its 64th child block,
// U+FCF6..U+FEFE apart from U+FEFF, falls through its switch into TOML_UNREACHABLE).
constexpr char32_t kMishandledFirst = 0xFCF6;
constexpr char32_t kMishandledLast = 0xFEFE;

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
    if (code >= kMishandledFirst && code <= kMishandledLast) {
      char name[16];
      std::snprintf(name, sizeof(name), "U+%04X", static_cast<unsigned>(code));
      throw ConfigError(source_name, line, "",
                        std::string("character ") + name + " is not supported (the TOML parser mishandles U+FCF6..U+FEFE)");
    }
    if (code == U'\n') ++line;
    i += length;
  }
}

}  // namespace rispa::config
