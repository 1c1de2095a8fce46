#pragma once
// Whole-file reads and writes for the tests (a missing file reads as empty: the checks that follow say what
// was expected in it).

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace rispa::testing {

inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

inline void write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

}  // namespace rispa::testing
