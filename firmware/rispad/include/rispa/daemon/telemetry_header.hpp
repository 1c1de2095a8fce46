#pragma once
// The self-describing header of a telemetry file: comment lines ("# key = value", TOML values) before the
// column names, saying how the file was made (firmware version and commit, the configuration file and its
// SHA-256, the effective model, plant and controller parameters after defaults, the program or the
// protocol). Built once before the run, off the control thread; every rotated file repeats it.

#include <optional>
#include <string>

#include "rispa/daemon/configuration.hpp"
#include "rispa/daemon/protocol.hpp"

namespace rispa::daemon {

// What the run does beside the configuration: the program (when no protocol runs) or the protocol.
struct RunDescription {
  const ProgramSpec* program = nullptr;
  const Protocol* protocol = nullptr;
  bool virtual_time = false;
  double duration_s = 0.0;
};

// Lowercase hex SHA-256 of the file's bytes (Nettle); "unreadable" when it cannot be read.
[[nodiscard]] std::string sha256_file_hex(const std::string& path);

// The comment lines, each "# ...\n".
[[nodiscard]] std::string telemetry_preamble(const Configuration& configuration, const RunDescription& run);

}  // namespace rispa::daemon
