#pragma once
// Shared by the harnesses: a finding is reported on stderr and abort()s, which libFuzzer records as a crash
// with the input that caused it (crash-<sha1> in the working directory).

#include <cstdio>
#include <cstdlib>
#include <string_view>

namespace rispa::fuzz {

[[noreturn]] inline void finding(std::string_view what, std::string_view detail = {}) {
  std::fprintf(stderr, "FUZZ FINDING: %.*s%s%.*s\n", static_cast<int>(what.size()), what.data(),
               detail.empty() ? "" : ": ", static_cast<int>(detail.size()), detail.data());
  std::abort();
}

}  // namespace rispa::fuzz
