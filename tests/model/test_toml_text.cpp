// The configuration text is checked before toml++ 3.3.0 parses it (toml_text.hpp): invalid UTF-8 and the
// code points its whitespace classifier mishandles (undefined behaviour, found by fuzz_config) are errors
// with file and line.
#include <catch2/catch.hpp>
#include <string>

#include "../support/temp_file.hpp"
#include "rispa/config/section_reader.hpp"

using rispa::config::ConfigError;
using rispa::config::parse_file;
using rispa::config::parse_string;

namespace {

std::string error_of(const std::string& text) {
  try {
    (void)parse_string(text, "f.toml");
  } catch (const ConfigError& error) {
    return error.what();
  }
  return "(parsed)";
}

}  // namespace

TEST_CASE("TOML text: the code points toml++ 3.3.0 mishandles are refused with their line", "[config]") {
  CHECK(
      error_of("\xef\xbb\xb5") ==
      "f.toml:1: character U+FEF5 is not supported (toml++ 3.3.0 mishandles U+00A1..U+0499, U+2C5E..U+3057, "
      "U+FB26..U+FEFE)");
  CHECK(error_of("\xcc\xaa").rfind("f.toml:1: character U+032A", 0) == 0);  // toml++ issue #295's input
  CHECK(error_of("# 37 \xc2\xb0"
                 "C\n")
            .rfind("f.toml:1: character U+00B0", 0) == 0);
  CHECK(error_of("\xe3\x80\x81").rfind("f.toml:1: character U+3001", 0) == 0);
  CHECK(error_of("g\xef\xaf\xb5").rfind("f.toml:1: character U+FBF5", 0) ==
        0);  // in a bare key (fuzz_config)
  CHECK(error_of("a = 1\n# x\n\xef\xb3\xb6 = 2\n").rfind("f.toml:3: character U+FCF6", 0) == 0);
  const rispa::testing::TempFile file("fef5.toml", "[loop]\n\xef\xbb\xb5");
  CHECK_THROWS_WITH(parse_file(file.path()), Catch::StartsWith(file.path() + ":2: character U+FEF5"));
}

TEST_CASE("TOML text: invalid UTF-8 is refused with its line, never parsed", "[config]") {
  CHECK(error_of("a = \"\xff\"\n") == "f.toml:1: not valid UTF-8 (TOML files must be)");
  CHECK(error_of("a = 1\nb = \"\xc0\xaf\"\n").rfind("f.toml:2: not valid UTF-8", 0) == 0);  // overlong
  CHECK(error_of("\xed\xa0\x80 = 1\n").rfind("f.toml:1: not valid UTF-8", 0) == 0);         // surrogate
  CHECK(error_of("a = 1\n#\xe2\x82").rfind("f.toml:2: not valid UTF-8", 0) == 0);           // truncated
  CHECK(error_of("\xf4\x90\x80\x80").rfind("f.toml:1: not valid UTF-8", 0) == 0);           // above U+10FFFF
}

TEST_CASE("TOML text: valid non-ASCII text in comments and strings still parses", "[config]") {
  CHECK(error_of("# 37 \xe2\x80\x94 \xf0\x9f\x98\x80\nname = \"\xe2\x80\x94 \xef\xbb\xbf \xe3\x80\x80\"\n") ==
        "(parsed)");
  CHECK(parse_string("a = \"\xef\xbf\xbd\"", "f.toml")["a"].value<std::string>() == "\xef\xbf\xbd");
}

TEST_CASE("TOML text: a table header that does not start with a key is refused with its line",
          "[config][fuzz]") {
  // toml++ 3.3.0 assumes a key there (its assertion in parse_key; undefined behaviour with clang and NDEBUG).
  CHECK(error_of("[#x]\n") == "f.toml:1: a table header must start with a key (bare or quoted), saw '#'");
  CHECK(error_of("a = 1\n\n  [ #]\n").rfind("f.toml:3: a table header must start with a key", 0) == 0);
  CHECK(error_of("[[#]]").rfind("f.toml:1: a table header must start with a key", 0) == 0);
  CHECK(error_of("[[ =x]]") == "f.toml:1: a table header must start with a key (bare or quoted), saw '='");
  CHECK(error_of("[.]") == "f.toml:1: a table header must start with a key (bare or quoted), saw '.'");
  CHECK(error_of("[\t!]") == "f.toml:1: a table header must start with a key (bare or quoted), saw '!'");
  CHECK(error_of("[\x01]").rfind(
            "f.toml:1: a table header must start with a key (bare or quoted), saw a non-printable", 0) == 0);
  // Lines counted through multi-line strings, as toml++ counts them.
  CHECK(error_of("s = \"\"\"\n[a]\n\"\"\"\nt = '''\n\n'''\n[#]\n").rfind("f.toml:7: a table header", 0) == 0);
  // The fuzz finding itself.
  const std::string path =
      std::string(RISPA_SOURCE_DIR) + "/tests/fuzz/regressions/config/toml_parse_key_assertion.toml";
  CHECK_THROWS_WITH(parse_file(path), Catch::StartsWith(path + ":5: a table header must start with a key"));
}

TEST_CASE("TOML text: a '}' where an array expects a value is refused with its line", "[config][fuzz]") {
  // toml++ 3.3.0 parses a value there without checking that it does not start at a terminator (its assertion
  // in parse_value; undefined behaviour with clang and NDEBUG).
  CHECK(error_of("c=[}") == "f.toml:1: '}' inside an array: expected a value, ',' or ']'");
  CHECK(error_of("a = 1\nc = [1,\n  }\n").rfind("f.toml:3: '}' inside an array", 0) == 0);
  CHECK(error_of("c = [ { a = [ } ] } ]").rfind("f.toml:1: '}' inside an array", 0) == 0);
  CHECK(error_of("t = { a = [1, 2 }").rfind("f.toml:1: '}' inside an array", 0) == 0);
  // Inline tables inside arrays, and braces inside strings and comments, still parse.
  CHECK(error_of("c = [ {a = 1}, { b = [ {c = 2} ] } ]\nd = [ \"}\", '}' ] # }\ne = [\n # }\n 1 ]\n") ==
        "(parsed)");
  const std::string path =
      std::string(RISPA_SOURCE_DIR) + "/tests/fuzz/regressions/config/toml_array_closing_brace.toml";
  CHECK_THROWS_WITH(parse_file(path), Catch::StartsWith(path + ":4: '}' inside an array"));
}

TEST_CASE("TOML text: headers with keys, and brackets inside values and strings, still parse", "[config]") {
  CHECK(error_of("[a]\n[ b ]\n[[c]]\n[[ d ]]\n[\"e f\"]\n['g']\n[h.\"i\"]\n[-]\n[_]\n[1]\n") == "(parsed)");
  // "[" starting a line inside an array value is a nested array, not a header (with a comment after it).
  CHECK(error_of("x = [\n  [ # first\n    1, 2],\n  [#second\n 3]\n]\n") == "(parsed)");
  CHECK(error_of("x = [ { a = [1] },\n  [\n#\n  ]\n]\n[t]\n") == "(parsed)");
  // ... nor inside strings, nor after a quoted key.
  CHECK(error_of("s = \"\"\"\n[#x]\n\"\"\"\nl = '''\n[=]'''\nq = \"[#\"\n\"k[\" = '[.'\n") == "(parsed)");
  CHECK(error_of("s = \"a\\\"[#\"\n[t]\n") == "(parsed)");
  CHECK(error_of("s = \"\"\"\"x\"\"\"\"\n[t]\n") == "(parsed)");
}
