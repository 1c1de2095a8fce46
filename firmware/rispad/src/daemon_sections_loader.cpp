#include "rispa/daemon/daemon_sections_loader.hpp"

#include <algorithm>
#include <filesystem>
#include <string>

#include "rispa/daemon/section_parsers.hpp"

namespace rispa::daemon {
namespace {

using config::SectionReader;

std::string count_mismatch(std::size_t got, const char* what, std::size_t expected) {
  return "has " + std::to_string(got) + " entries for " + std::to_string(expected) + " " + what;
}

using config::format_number;

// `periods` loop periods as a time, for the messages: "5 periods (100 ms)".
std::string periods_text(int64_t periods, double period_ms) {
  return std::to_string(periods) + " periods (" + format_number(static_cast<double>(periods) * period_ms) +
         " ms)";
}

// A count of periods whose duration must lie in [min_ms, max_ms] (the bounds of daemon_config.hpp).
void require_window(SectionReader& section, std::string_view key, int64_t periods, double period_ms,
                    double min_ms, double max_ms, const std::string& why) {
  const double window_ms = static_cast<double>(periods) * period_ms;
  if (window_ms >= min_ms && window_ms <= max_ms) return;
  section.fail(key, periods_text(periods, period_ms) + " at the " + format_number(period_ms) +
                        " ms loop period is " +
                        (window_ms < min_ms ? "shorter than " + format_number(min_ms)
                                            : "longer than " + format_number(max_ms)) +
                        " ms: " + why);
}

// The checks between a sensor and the loop, the limits: each names the sensor's key.
void check_sensor(SectionReader& table, const drivers::vcnl4040::SensorConfig& sensor,
                  const DaemonSections& sections) {
  const double period_ms = static_cast<double>(sections.loop.period_ns) * 1e-6;
  const double sample_ms = drivers::vcnl4040::sample_period_ms(sensor.integration_time, sensor.duty);
  if (sample_ms > period_ms * (1.0 + 1e-9)) {
    table.fail(table.has("integration_time") || !table.has("duty") ? "integration_time" : "duty",
               "the sensor samples every " + format_number(sample_ms) +
                   " ms (integration time x duty), slower than the " + format_number(period_ms) +
                   " ms loop period: positions would be stale and read as a stuck sensor");
  }
  require_window(table, "stuck_periods", sensor.stuck_periods, period_ms, 0.0, kMaxStuckWindowMs,
                 "a frozen position hides the ring from the controller and the stroke guard for that long");
  const double recovery_s = static_cast<double>(sensor.recovery_periods) * period_ms * 1e-3;
  if (recovery_s > sections.limits.self_test_timeout_s / 2.0) {
    table.fail("recovery_periods", periods_text(sensor.recovery_periods, period_ms) +
                                       " do not fit in half of [limits] self_test_timeout_s (" +
                                       format_number(sections.limits.self_test_timeout_s) +
                                       " s): the self-test could never pass");
  }
  const double table_end_mm = sensor.calibration.back().distance_mm;
  if (table_end_mm < sections.limits.stroke_max_mm) {
    table.fail("calibration_mm",
               "ends at " + format_number(table_end_mm) + " mm, short of [limits] stroke_max_mm (" +
                   format_number(sections.limits.stroke_max_mm) +
                   " mm): a position past the table reads as its end, so the stroke guard could "
                   "never see it");
  }
}

void check_valve_node(SectionReader& node, const DaemonSections& sections) {
  const double period_ms = static_cast<double>(sections.loop.period_ns) * 1e-6;
  const drivers::valve_node::ValveNodeConfig& valve = sections.valve_node;
  if (valve.feedback_timeout_ms < 2.0 * period_ms) {
    node.fail("feedback_timeout_ms", "must be at least two loop periods (" + format_number(2.0 * period_ms) +
                                         " ms): pressure feedback comes once per period");
  }
  require_window(node, "stuck_open_window_periods", valve.stuck_open_window_periods, period_ms,
                 kMinStuckOpenWindowMs, kMaxStuckOpenWindowMs,
                 "it must outlast the regulator's lag and flag a stuck valve within 1 s");
  const double p_max_kpa =
      *std::max_element(sections.limits.p_max_kpa.begin(), sections.limits.p_max_kpa.end());
  const double max_margin_kpa = kMaxStuckOpenMarginFraction * p_max_kpa;
  if (valve.stuck_open_margin_kpa > max_margin_kpa) {
    node.fail("stuck_open_margin_kpa", format_number(valve.stuck_open_margin_kpa) +
                                           " kPa is more than a quarter of p_max (" +
                                           format_number(max_margin_kpa) +
                                           " kPa): a valve stuck open while vented would go unnoticed");
  }
}

void check_limits(SectionReader& section, const DaemonSections& sections) {
  const double period_ms = static_cast<double>(sections.loop.period_ns) * 1e-6;
  const LimitsConfig& limits = sections.limits;
  const double full_scale_kpa = sections.valve_node.full_scale_kpa;
  if (!(limits.p_trip_kpa < full_scale_kpa)) {
    section.fail("p_trip_kpa",
                 "must be below [valve_node] full_scale_kpa (" + format_number(full_scale_kpa) +
                     " kPa): the node's pressure feedback saturates there, so the guard could never trip");
  }
  require_window(section, "persistence_periods", limits.persistence_periods, period_ms, 0.0,
                 kMaxGuardWindowMs, "the guard must vent within the valve node's own 100 ms RPDO timeout");
  const double p_max_kpa = *std::max_element(limits.p_max_kpa.begin(), limits.p_max_kpa.end());
  const double full_swing_kpa_per_s = p_max_kpa / (period_ms * 1e-3);
  if (p_max_kpa > 0.0 && limits.rate_limit_kpa_per_s > full_swing_kpa_per_s) {
    section.fail("rate_limit_kpa_per_s", "must be at most p_max per loop period (" +
                                             format_number(full_swing_kpa_per_s) +
                                             " kPa/s): a larger limit can never act");
  }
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
  for (std::size_t i = 0; i < sensor_tables.size(); ++i)
    sections.sensors.push_back(parse_sensor(sensor_tables[i], i));
  const std::size_t channels = sections.sensors.size();
  if (hcs_count && *hcs_count != channels) {
    throw config::ConfigError(root.file(), root.line_of("sensor"), "sensor",
                              count_mismatch(channels, "HCS in [model]", *hcs_count));
  }
  for (std::size_t i = 0; i < channels; ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      const auto& a = sections.sensors[i];
      const auto& b = sections.sensors[j];
      // Every VCNL4040 answers at 0x60: two on the same bus need distinct mux channels.
      if (a.bus_path == b.bus_path &&
          (!a.mux || !b.mux || (a.mux->address == b.mux->address && a.mux->channel == b.mux->channel))) {
        throw config::ConfigError(root.file(), sensor_tables[i].line(),
                                  "sensor[" + std::to_string(i + 1) + "]",
                                  "shares bus " + a.bus_path + " and mux channel with sensor[" +
                                      std::to_string(j + 1) + "] (both answer at address 0x60)");
      }
    }
  }

  auto node = root.table("valve_node");
  sections.valve_node = parse_valve_node(node);
  sections.valve_node.channel_count = channels;
  if (channels > 8) node.fail("node_id", "one valve node drives at most 8 HCS");
  {
    auto gpio = root.table("gpio");
    sections.gpio = parse_gpio(gpio);
  }
  auto limits = root.table("limits");
  sections.limits = parse_limits(limits);
  if (sections.limits.p_max_kpa.size() == 1)
    sections.limits.p_max_kpa.assign(channels, sections.limits.p_max_kpa[0]);
  if (sections.limits.p_max_kpa.size() != channels) {
    limits.fail("p_max_kpa", count_mismatch(sections.limits.p_max_kpa.size(), "HCS", channels));
  }
  for (const double p_max : sections.limits.p_max_kpa) {
    if (p_max > sections.valve_node.full_scale_kpa)
      limits.fail("p_max_kpa", "is above the valve node's full_scale_kpa");
  }
  // Values each fine alone that together would keep a safety check from acting (daemon_config.hpp bounds).
  check_limits(limits, sections);
  check_valve_node(node, sections);
  for (std::size_t i = 0; i < channels; ++i) check_sensor(sensor_tables[i], sections.sensors[i], sections);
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
      spec.trajectory_file =
          (std::filesystem::path(root.file()).parent_path() / spec.trajectory_file).string();
    }
  }
  if (auto protocol = root.table_if("protocol")) {
    sections.protocol = parse_protocol_section(*protocol);
    if (std::filesystem::path(sections.protocol.file).is_relative()) {
      sections.protocol.file =
          (std::filesystem::path(root.file()).parent_path() / sections.protocol.file).string();
    }
  }
  return sections;
}

}  // namespace rispa::daemon
