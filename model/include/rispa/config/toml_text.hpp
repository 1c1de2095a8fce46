#pragma once
// Checks a configuration's text before toml++ parses it: toml++ 3.3.0 has undefined behaviour on some input
// (issues marzer/tomlplusplus#295 and #190: its whitespace classifier reaches TOML_UNREACHABLE for the valid
// code points U+00A1..U+0499, U+2C5E..U+3057 and U+FB26..U+FEFE; fuzz_config found U+FEF5), and TOML must be
// valid UTF-8 anyway. Until toml++ is fixed, those characters are refused anywhere in a configuration. Its
// table header parser also assumes a key after "[" or "[[" (an assertion, or undefined behaviour with clang
// and NDEBUG, on "[#", "[=", "[." ...): such a header is refused here with its line.

#include <string>
#include <string_view>

namespace rispa::config {

// Throws ConfigError naming `source_name` and the line of the first byte sequence that is not valid UTF-8
// or is a code point toml++ mishandles, or of the first table header that does not start with a key.
void check_toml_text(std::string_view text, const std::string& source_name);

}  // namespace rispa::config
