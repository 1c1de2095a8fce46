// rispad --check-config on the shipped configurations and on broken ones: every broken file of configs/
// (its `# expect` lines say what it must be rejected for) makes it exit 2 with a message naming the file,
// the line and the key.

#include <sys/stat.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "process.hpp"

namespace {

const std::string kConfigs = std::string(RISPA_SOURCE_DIR) + "/tests/firmware/daemon/configs/";

// What a broken configuration says of itself in its `# expect <what>: <text>` lines: the key the message
// names in "key '<key>'" (none for a syntax error), a text on the line it must name (none: line 1, the
// file's root) and a word of the message.
struct Expectation {
  std::string key;
  std::string line_marker;
  std::string message;
};

Expectation expectation_of(const std::string& path) {
  Expectation expected;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    for (auto [prefix, field] :
         {std::pair{"# expect key: ", &expected.key}, std::pair{"# expect line: ", &expected.line_marker},
          std::pair{"# expect message: ", &expected.message}}) {
      if (line.rfind(prefix, 0) == 0) *field = line.substr(std::string(prefix).size());
    }
  }
  return expected;
}

// 1-based number of the first line, other than the expectation's, that contains `marker`.
int line_of(const std::string& path, const std::string& marker) {
  std::ifstream in(path);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.rfind("# expect ", 0) != 0 && line.find(marker) != std::string::npos) return number;
  }
  FAIL("marker '" << marker << "' not in " << path);
  return 0;
}

// The broken configurations: every file of configs/ but the valid_*.toml ones, in name order.
std::vector<std::string> broken_configurations() {
  std::vector<std::string> paths;
  for (const auto& entry : std::filesystem::directory_iterator(kConfigs)) {
    if (entry.path().filename().string().rfind("valid_", 0) != 0) paths.push_back(entry.path().string());
  }
  std::sort(paths.begin(), paths.end());
  return paths;
}

}  // namespace

TEST_CASE("check-config accepts the shipped configurations", "[daemon][config][e2e]") {
  rispa::testing::ScratchDir scratch;
  for (const char* name : {"config/sim.toml", "config/rispa.toml", "config/fh_vs_sdre.toml"}) {
    std::string out;
    std::string err;
    const std::string path = std::string(RISPA_SOURCE_DIR) + "/" + name;
    const int code =
        rispa::testing::run({RISPAD_PATH, "--check-config", path}, scratch.file("ok"), &out, &err);
    INFO(name << ": " << err);
    CHECK(code == 0);
    CHECK(out.find(": ok") != std::string::npos);
  }
}

TEST_CASE("check-config rejects broken configurations with file, line and key", "[daemon][config][e2e]") {
  rispa::testing::ScratchDir scratch;
  const std::vector<std::string> broken_files = broken_configurations();
  REQUIRE_FALSE(broken_files.empty());
  for (const std::string& path : broken_files) {
    const Expectation expected = expectation_of(path);
    std::string err;
    const int code =
        rispa::testing::run({RISPAD_PATH, "--check-config", path}, scratch.file("broken"), nullptr, &err);
    INFO(path << " -> " << err);
    REQUIRE_FALSE(expected.message.empty());  // every broken file says what it must be rejected for
    CHECK(code == 2);
    const int line = expected.line_marker.empty() ? 1 : line_of(path, expected.line_marker);
    CHECK(err.find(path + ":" + std::to_string(line) + ":") != std::string::npos);
    if (!expected.key.empty()) CHECK(err.find("key '" + expected.key + "'") != std::string::npos);
    CHECK(err.find(expected.message) != std::string::npos);
  }
}

TEST_CASE("check-config: usage errors exit 2, the valid base exits 0", "[daemon][config][e2e]") {
  rispa::testing::ScratchDir scratch;
  CHECK(rispa::testing::run({RISPAD_PATH, "--no-such-option"}, scratch.file("usage")) == 2);
  CHECK(rispa::testing::run({RISPAD_PATH, "--check-config", scratch.file("missing.toml")},
                            scratch.file("missing")) == 2);
  std::string base_err;
  const int base = rispa::testing::run({RISPAD_PATH, "--check-config", kConfigs + "valid_base.toml"},
                                       scratch.file("base"), nullptr, &base_err);
  INFO(base_err);
  CHECK(base == 0);
  // The hold after a program is planned in chunks: a long horizon no longer meets a sample limit.
  std::string hold_err;
  const int hold = rispa::testing::run({RISPAD_PATH, "--check-config", kConfigs + "valid_long_hold.toml"},
                                       scratch.file("hold"), nullptr, &hold_err);
  INFO(hold_err);
  CHECK(hold == 0);
}

TEST_CASE("check-config and start-up refuse a trajectory that is not a regular file, at once",
          "[daemon][config][e2e]") {
  rispa::testing::ScratchDir scratch;
  // valid_base.toml with its [program] replaced by a trajectory at `file`.
  const auto config_with_trajectory = [&](const std::string& file) {
    std::string base = rispa::testing::read_file(kConfigs + "valid_base.toml");
    base.erase(base.find("[program]"));
    const std::string path = scratch.file("trajectory.toml");
    std::ofstream(path) << base << "[program]\ntype = \"trajectory\"\nfile = \"" << file << "\"\n";
    return path;
  };
  const std::string fifo = scratch.file("trajectory.fifo");
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  // A FIFO blocked the reader until a writer came (for ever: --check-config never returned); a
  // directory read as an empty stream was "...:0: read error".
  for (const auto& [file, why] : {std::pair{fifo, "is a FIFO, not a regular file"},
                                  std::pair{scratch.path(), "is a directory, not a regular file"}}) {
    const std::string config = config_with_trajectory(file);
    std::string err;
    const int code = rispa::testing::run({RISPAD_PATH, "--check-config", config}, scratch.file("check"),
                                         nullptr, &err, std::chrono::milliseconds(10000));
    INFO(file << ": " << err);
    CHECK(code == 2);
    CHECK(err.find(file + ": " + why) != std::string::npos);
    const int start =
        rispa::testing::run({RISPAD_PATH, "--config", config, "--virtual-time", "--duration", "1"},
                            scratch.file("start"), nullptr, &err, std::chrono::milliseconds(10000));
    CHECK(start == 1);
    CHECK(err.find("cannot start: " + file + ": " + why) != std::string::npos);
  }
}
