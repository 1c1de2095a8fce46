#pragma once
// Command-line overrides of single configuration values ("section.key=value", rispad --set): applied to the
// parsed file before it is read, so that the file's own parser checks them. The value is TOML (2.5, true, [1,
// 2], "text"); a bare word that is not TOML reads as a string (mode=sdre).

#include <toml++/toml.h>

#include <span>
#include <string>
#include <vector>

#include "rispa/config/section_reader.hpp"

namespace rispa::config {

struct Override {
  std::string key;           // dotted: "controller.mode"
  toml::table value_holder;  // {"v": value}
};

// Parses "section.key=value"; a malformed one is a ConfigError on "--set:N" (N: its position, from 1).
std::vector<Override> parse_overrides(std::span<const std::string> assignments);

// Sets every override's value in `root`, creating missing tables; a path through a non-table is a
// ConfigError.
void apply_overrides(toml::table& root, const std::vector<Override>& overrides);

// An error about an overridden key (or a table on its path) as an error of that --set; any other error as it
// is.
[[noreturn]] void rethrow_for_overrides(const ConfigError& error, const std::vector<Override>& overrides);

}  // namespace rispa::config
