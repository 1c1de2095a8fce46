#pragma once
// Whole-file reads and writes for the tests (a missing file reads as empty: the checks that follow say what
// was expected in it; a write that fails throws, naming the file).

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace rispa::testing {

inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

inline void write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

// Replaces the first `from` in `text` with `to`; a `from` that is not there is the test's error, named.
inline void replace_once(std::string& text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at == std::string::npos)
    throw std::invalid_argument("replace_once: \"" + from + "\" is not in the text");
  text.replace(at, from.size(), to);
}

}  // namespace rispa::testing
