#pragma once
// Parsers of the daemon's own TOML sections. Each reads one section through the strict
// SectionReader (unknown keys, wrong types, out-of-range values → ConfigError with file, line and
// key) and checks what a single section can check; cross-section checks (channel counts, the bounds
// between sections) are in daemon_sections_loader.cpp.

#include <cstddef>
#include <vector>

#include "rispa/config/section_reader.hpp"
#include "rispa/daemon/daemon_config.hpp"

namespace rispa::daemon {

Backend parse_hardware(config::SectionReader& section);
LoopConfig parse_loop(config::SectionReader& section);
RtConfig parse_rt(config::SectionReader& section, RtFailurePolicy default_policy);
// The [[sensor]] table `index` (0-based), named "hcs<index + 1>" in the driver's messages.
drivers::vcnl4040::SensorConfig parse_sensor(config::SectionReader& section, std::size_t index);
drivers::valve_node::ValveNodeConfig parse_valve_node(config::SectionReader& section);
drivers::gpio::GpioConfig parse_gpio(config::SectionReader& section);
LimitsConfig parse_limits(config::SectionReader& section);
TelemetryConfig parse_telemetry(config::SectionReader& section);
SocketConfig parse_socket(config::SectionReader& section);
// `channel_count` sizes the per-HCS arrays (targets, phases).
ProgramSpec parse_program_spec(config::SectionReader& section, std::size_t channel_count);
ProgramConfig parse_program(config::SectionReader& section, std::size_t channel_count);
ProtocolConfig parse_protocol_section(config::SectionReader& section);

}  // namespace rispa::daemon
