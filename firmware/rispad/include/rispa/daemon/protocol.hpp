#pragma once
// An experiment protocol: a TOML file of timed phases run one after the other in one rispad run
// (firmware/rispad/README.md "Protocols"). Read strictly, like the configuration: an unknown key, a
// missing or non-positive duration, an unknown phase type or a phase program that is itself invalid (a
// reference beyond the stroke, a trajectory file that does not load, a plan too large) is a
// config::ConfigError naming the file, the line and the key (`phase[2].duration_s`), before anything moves.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "rispa/daemon/configuration.hpp"

namespace rispa::daemon {

struct ProtocolPhase {
  std::string name;
  ProgramSpec spec;         // the phase's program (kind rest and hold only here)
  double duration_s = 0.0;  // of one repetition; with until = "end" the program's own duration
  bool until_end = false;
  int repeat = 1;          // the program runs this many times back to back (each from its own t = 0)
  bool from_rest = false;  // the program starts from rest and the estimator restarts (see README)
  int64_t line = 0;

  [[nodiscard]] double total_s() const noexcept { return duration_s * repeat; }
};

struct Protocol {
  std::string file;
  std::vector<ProtocolPhase> phases;

  [[nodiscard]] double total_s() const noexcept;
};

// At most this many phases (the telemetry column is a 16-bit index) and repetitions per phase.
inline constexpr std::size_t kMaxProtocolPhases = 1000;
inline constexpr int kMaxPhaseRepeat = 100000;
inline constexpr std::uintmax_t kMaxProtocolBytes = std::uintmax_t{1} << 20;

// Reads and validates `path` against `configuration` (every phase program is checked as --check-config
// checks [program]; trajectory files are read). Trajectory files are relative to the protocol file.
Protocol load_protocol(const std::string& path, const Configuration& configuration);

}  // namespace rispa::daemon
