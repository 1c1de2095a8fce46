#include "rispa/daemon/daemon_sections_loader.hpp"

#include <filesystem>
#include <string>

#include "rispa/daemon/section_parsers.hpp"

namespace rispa::daemon {
namespace {

using config::SectionReader;

std::string count_mismatch(std::size_t got, const char* what, std::size_t expected) {
  return "has " + std::to_string(got) + " entries for " + std::to_string(expected) + " " + what;
}

}  // namespace

DaemonSections read_daemon_sections(SectionReader& root, std::optional<std::size_t> hcs_count) {
  DaemonSections sections;
  {
    auto hardware = root.table("hardware");
    sections.backend = parse_hardware(hardware);
  }
  if (auto loop = root.table_if("loop")) sections.loop = parse_loop(*loop);
  // The board refuses to arm without real time; the simulation only warns (issue 6).
  const RtFailurePolicy default_policy =
      sections.backend == Backend::linux_drivers ? RtFailurePolicy::refuse : RtFailurePolicy::degrade;
  sections.rt.on_failure = default_policy;
  if (auto rt = root.table_if("rt")) sections.rt = parse_rt(*rt, default_policy);

  auto sensor_tables = root.table_array("sensor");
  if (sensor_tables.empty()) {
    throw config::ConfigError(root.file(), root.line(), "sensor", "required section [[sensor]] is missing");
  }
  for (auto& table : sensor_tables) sections.sensors.push_back(parse_sensor(table));
  const std::size_t channels = sections.sensors.size();
  if (hcs_count && *hcs_count != channels) {
    throw config::ConfigError(root.file(), root.line_of("sensor"), "sensor",
                              count_mismatch(channels, "HCS in [model]", *hcs_count));
  }
  for (std::size_t i = 0; i < channels; ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      const SensorConfig& a = sections.sensors[i];
      const SensorConfig& b = sections.sensors[j];
      // Every VCNL4040 answers at 0x60: two on the same bus need distinct mux channels.
      if (a.bus == b.bus && (!a.mux_address || !b.mux_address ||
                             (*a.mux_address == *b.mux_address && a.mux_channel == b.mux_channel))) {
        throw config::ConfigError(root.file(), a.line, "sensor[" + std::to_string(i + 1) + "]",
                                  "shares bus " + std::to_string(a.bus) + " and mux channel with sensor[" +
                                      std::to_string(j + 1) + "] (both answer at address 0x60)");
      }
    }
  }

  {
    auto node = root.table("valve_node");
    sections.valve_node = parse_valve_node(node);
    if (channels > 8) node.fail("node_id", "one valve node drives at most 8 HCS");
  }
  {
    auto gpio = root.table("gpio");
    sections.gpio = parse_gpio(gpio);
  }
  {
    auto limits = root.table("limits");
    sections.limits = parse_limits(limits);
    if (sections.limits.p_max_kpa.size() == 1) sections.limits.p_max_kpa.assign(channels, sections.limits.p_max_kpa[0]);
    if (sections.limits.p_max_kpa.size() != channels) {
      limits.fail("p_max_kpa", count_mismatch(sections.limits.p_max_kpa.size(), "HCS", channels));
    }
    for (const double p_max : sections.limits.p_max_kpa) {
      if (p_max > sections.valve_node.full_scale_kpa) {
        limits.fail("p_max_kpa", "is above the valve node's full_scale_kpa");
      }
    }
  }
  if (auto telemetry = root.table_if("telemetry")) sections.telemetry = parse_telemetry(*telemetry);
  {
    auto socket = root.table("socket");
    sections.socket = parse_socket(socket);
  }
  if (auto program = root.table_if("program")) {
    sections.program = parse_program(*program, channels);
    ProgramSpec& spec = sections.program.spec;
    if (spec.kind == ProgramKind::trajectory && std::filesystem::path(spec.trajectory_file).is_relative()) {
      // Relative to the configuration file, so a configuration and its trajectory travel together.
      spec.trajectory_file = (std::filesystem::path(root.file()).parent_path() / spec.trajectory_file).string();
    }
  }
  return sections;
}

}  // namespace rispa::daemon
