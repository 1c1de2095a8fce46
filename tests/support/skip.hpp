#pragma once
// Catch2 v2 has no "skipped" outcome. Every ctest entry runs one TEST_CASE in its own process and
// treats exit code 4 as SKIPPED (see tests/CMakeLists.txt), so a test that needs hardware the machine
// lacks calls skip_test() with the reason: ctest then reports it skipped, never passed.
#include <cstdio>
#include <cstdlib>
#include <string>

namespace rispa::testing {

[[noreturn]] inline void skip_test(const std::string& reason) {
  std::fprintf(stdout, "SKIPPED: %s\n", reason.c_str());
  std::fflush(stdout);
  std::_Exit(4);
}

}  // namespace rispa::testing
