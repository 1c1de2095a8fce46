#pragma once
// Reads every daemon-owned section of the root table and checks them against each other
// (one sensor, one valve output and one p_max per HCS). The caller reads the sections owned by
// model/ and control/ from the same root reader and calls root.reject_unknown_keys() last.

#include <cstddef>
#include <optional>

#include "rispa/config/section_reader.hpp"
#include "rispa/daemon/daemon_config.hpp"

namespace rispa::daemon {

// `hcs_count`: the number of HCS the [model] section describes (when known), checked against the
// number of [[sensor]] tables.
DaemonSections read_daemon_sections(config::SectionReader& root, std::optional<std::size_t> hcs_count);

}  // namespace rispa::daemon
