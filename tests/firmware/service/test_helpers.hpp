#pragma once
// Small helpers shared by the service tests: a line reader (whole files and the scratch directory are
// tests/support's).
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "../../support/scratch_dir.hpp"
#include "../../support/text_file.hpp"

namespace rispa::testing {

inline std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

}  // namespace rispa::testing
