#pragma once
// A program given as JSON (the socket's `program` request, `rispad --program`) is checked by the
// same strict parser as the [program] section: the object becomes a TOML table first, so every
// key has one definition and one set of limits.

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>

#include "rispa/daemon/daemon_config.hpp"

namespace rispa::daemon {

// Ignores "cmd". Throws config::ConfigError naming the key (file: `source`).
ProgramSpec program_spec_from_json(const nlohmann::json& request, std::size_t hcs_count,
                                   const std::string& source);

}  // namespace rispa::daemon
