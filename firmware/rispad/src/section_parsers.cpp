#include "rispa/daemon/section_parsers.hpp"

#include <cmath>
#include <sstream>
#include <string>

#include "drivers/vcnl4040/config.hpp"

namespace rispa::daemon {
namespace {

using config::SectionReader;

int to_int(int64_t value) { return static_cast<int>(value); }
// For values the reader has already range-checked to be non-negative.
uint32_t to_u32(int64_t value) { return static_cast<uint32_t>(value); }
unsigned to_unsigned(int64_t value) { return static_cast<unsigned>(value); }

int integer_in_set(SectionReader& section, std::string_view key, int64_t fallback,
                   const std::vector<int64_t>& allowed) {
  const int64_t value = section.integer_or(key, fallback, allowed.front(), allowed.back());
  for (const int64_t candidate : allowed) {
    if (candidate == value) return to_int(value);
  }
  std::string list;
  for (const int64_t candidate : allowed) list += (list.empty() ? "" : ", ") + std::to_string(candidate);
  section.fail(key, "value " + std::to_string(value) + " is not one of: " + list);
}

// A register field given by the physical value of one of its `codes` codes (50 .. 200 for the LED current in
// mA): the code. `value_of` is the driver's table of the field.
template <typename Code, typename ValueOf>
Code code_by_value(SectionReader& section, std::string_view key, Code fallback, unsigned codes,
                   ValueOf value_of) {
  std::vector<int64_t> allowed;
  for (unsigned code = 0; code < codes; ++code)
    allowed.push_back(static_cast<int64_t>(value_of(static_cast<Code>(code))));
  const int value = integer_in_set(section, key, static_cast<int64_t>(value_of(fallback)), allowed);
  for (unsigned code = 0; code < codes; ++code) {
    if (allowed[code] == value) return static_cast<Code>(code);
  }
  return fallback;  // not reached: integer_in_set accepts only the listed values
}

// The same for a field given by name ("1.5T"): `name_of` is the driver's table of the field, as text.
template <typename Code, typename NameOf>
Code code_by_name(SectionReader& section, std::string_view key, Code fallback, unsigned codes,
                  NameOf name_of) {
  std::vector<std::string> names;
  for (unsigned code = 0; code < codes; ++code) names.push_back(name_of(static_cast<Code>(code)));
  const std::string name = section.choice_or(key, name_of(fallback), names);
  for (unsigned code = 0; code < codes; ++code) {
    if (names[code] == name) return static_cast<Code>(code);
  }
  return fallback;  // not reached: choice_or accepts only the listed names
}

void require_strictly_increasing(SectionReader& section, std::string_view key,
                                 const std::vector<double>& values) {
  for (std::size_t i = 1; i < values.size(); ++i) {
    if (!(values[i] > values[i - 1])) {
      section.fail(key, "must be strictly increasing (element " + std::to_string(i + 1) + ")");
    }
  }
}

void require_strictly_decreasing(SectionReader& section, std::string_view key,
                                 const std::vector<double>& values) {
  for (std::size_t i = 1; i < values.size(); ++i) {
    if (!(values[i] < values[i - 1])) {
      section.fail(key, "must fall strictly as the position grows (element " + std::to_string(i + 1) +
                            "): the target moves away from the sensor as the HCS contracts");
    }
  }
}

std::string required_choice(SectionReader& section, std::string_view key,
                            const std::vector<std::string>& choices) {
  const std::string value = section.string(key);
  return section.choice_or(key, value, choices);
}

}  // namespace

Backend parse_hardware(SectionReader& section) {
  const std::string backend = required_choice(section, "backend", {"linux", "sim"});
  section.reject_unknown_keys();
  return backend == "linux" ? Backend::linux_drivers : Backend::simulation;
}

LoopConfig parse_loop(SectionReader& section) {
  LoopConfig loop;
  const double period_ms = section.number_or("period_ms", 20.0, 1.0, kMaxPeriodMs);
  loop.period_ns = static_cast<int64_t>(std::llround(period_ms * 1e6));
  loop.duration_s = section.number_or("duration_s", 0.0, 0.0, 1e7);
  loop.virtual_time = section.boolean_or("virtual_time", false);
  section.reject_unknown_keys();
  return loop;
}

RtConfig parse_rt(SectionReader& section, RtFailurePolicy default_policy) {
  RtConfig rt;
  rt.priority = to_int(section.integer_or("priority", 80, 1, 99));
  rt.cpu = to_int(section.integer_or("cpu", -1, -1, 1023));
  rt.lock_memory = section.boolean_or("lock_memory", true);
  rt.prefault_stack_bytes = section.integer_or("prefault_stack_kib", 256, 0, 512) * 1024;
  const std::string fallback = default_policy == RtFailurePolicy::refuse ? "refuse" : "degrade";
  rt.on_failure = section.choice_or("on_failure", fallback, {"refuse", "degrade"}) == "refuse"
                      ? RtFailurePolicy::refuse
                      : RtFailurePolicy::degrade;
  section.reject_unknown_keys();
  return rt;
}

drivers::vcnl4040::SensorConfig parse_sensor(SectionReader& section, std::size_t index) {
  namespace vcnl = drivers::vcnl4040;
  vcnl::SensorConfig sensor;  // the driver's defaults are the keys' defaults
  sensor.name = "hcs" + std::to_string(index + 1);
  sensor.bus_path = "/dev/i2c-" + std::to_string(section.integer("bus", 0, 255));
  if (section.has("mux_address")) {
    sensor.mux = vcnl::MuxChannel{static_cast<uint8_t>(section.integer("mux_address", 0x70, 0x77)),
                                  static_cast<uint8_t>(section.integer("mux_channel", 0, 7))};
  } else if (section.has("mux_channel")) {
    section.fail("mux_channel", "needs mux_address (the TCA9548A the channel belongs to)");
  }
  // Each register field by the physical value of its codes (registers.hpp's tables, nothing repeated here).
  sensor.integration_time =
      code_by_name(section, "integration_time", sensor.integration_time, 8, [](auto code) {
        std::ostringstream name;
        name << vcnl::integration_time_factor(code) << "T";
        return name.str();
      });
  sensor.led_current = code_by_value(section, "led_current_ma", sensor.led_current, 8, vcnl::led_current_ma);
  sensor.duty = code_by_value(section, "duty", sensor.duty, 4, vcnl::duty_divisor);
  sensor.multi_pulse = code_by_value(section, "multipulse", sensor.multi_pulse, 4, vcnl::pulse_count);
  sensor.persistence = code_by_value(section, "persistence", sensor.persistence, 4,
                                     [](vcnl::Persistence code) { return static_cast<unsigned>(code) + 1; });
  sensor.smart_persistence = section.boolean_or("smart_persistence", sensor.smart_persistence);
  sensor.output_16bit = section.boolean_or("output_16bit", sensor.output_16bit);

  sensor.stuck_periods =
      to_u32(section.integer_or("stuck_periods", sensor.stuck_periods, kMinStuckPeriods, 100000));
  sensor.recovery_periods =
      to_u32(section.integer_or("recovery_periods", sensor.recovery_periods, 1, 100000));
  const std::vector<double> position_mm = section.number_array("calibration_mm", -50.0, 100.0);
  const std::vector<double> counts =
      section.number_array("calibration_counts", 0.0, vcnl::full_scale_counts(sensor.output_16bit));
  if (position_mm.size() < 2) section.fail("calibration_mm", "needs at least two points");
  if (position_mm.size() > vcnl::kMaxCalibrationPoints) {
    section.fail("calibration_mm", "has " + std::to_string(position_mm.size()) +
                                       " points, more than the limit of " +
                                       std::to_string(vcnl::kMaxCalibrationPoints));
  }
  if (counts.size() != position_mm.size()) {
    section.fail("calibration_counts", "has " + std::to_string(counts.size()) +
                                           " points, calibration_mm has " +
                                           std::to_string(position_mm.size()));
  }
  require_strictly_increasing(section, "calibration_mm", position_mm);
  require_strictly_decreasing(section, "calibration_counts", counts);
  for (std::size_t k = 0; k < counts.size(); ++k) sensor.calibration.push_back({counts[k], position_mm[k]});
  section.reject_unknown_keys();
  return sensor;
}

drivers::valve_node::ValveNodeConfig parse_valve_node(SectionReader& section) {
  drivers::valve_node::ValveNodeConfig node;  // the driver's defaults are the keys' defaults
  node.interface = section.string_or("interface", node.interface);
  if (node.interface.empty() || node.interface.size() >= 16) {
    section.fail("interface", "must be a network interface name of 1 to 15 characters");
  }
  node.node_id = static_cast<uint8_t>(section.integer_or("node_id", node.node_id, 1, 127));
  node.full_scale_kpa = section.number_or("full_scale_kpa", node.full_scale_kpa, 1.0, 1000.0);
  node.heartbeat_timeout_ms = to_u32(section.integer_or("heartbeat_timeout_ms", node.heartbeat_timeout_ms,
                                                        kMinHeartbeatTimeoutMs, kMaxHeartbeatTimeoutMs));
  node.feedback_timeout_ms =
      to_u32(section.integer_or("feedback_timeout_ms", node.feedback_timeout_ms, 10, kMaxFeedbackTimeoutMs));
  node.recovery_periods = to_u32(section.integer_or("recovery_periods", node.recovery_periods, 1, 100000));
  node.node_rpdo_timeout_ms = to_u32(
      section.integer_or("node_rpdo_timeout_ms", node.node_rpdo_timeout_ms, 10, kMaxNodeRpdoTimeoutMs));
  node.stuck_open_margin_kpa =
      section.number_or("stuck_open_margin_kpa", node.stuck_open_margin_kpa, kMinStuckOpenMarginKpa, 1000.0);
  node.stuck_open_window_periods =
      to_u32(section.integer_or("stuck_open_window_periods", node.stuck_open_window_periods, 1, 100000));
  section.reject_unknown_keys();
  return node;
}

drivers::gpio::GpioConfig parse_gpio(SectionReader& section) {
  drivers::gpio::GpioConfig gpio;  // the driver's defaults are the keys' defaults
  gpio.chip = section.string_or("chip", gpio.chip);
  if (gpio.chip.empty()) section.fail("chip", "must name a GPIO chip (name, number or /dev/gpiochipN path)");
  gpio.consumer = section.string_or("consumer", gpio.consumer);
  if (gpio.consumer.empty() || gpio.consumer.size() > 31)
    section.fail("consumer", "must be 1 to 31 characters");
  gpio.valve_enable.offset = to_unsigned(section.integer("valve_enable_line", 0, 1023));
  gpio.estop.offset = to_unsigned(section.integer("estop_line", 0, 1023));
  if (section.has("status_line")) {
    gpio.status_led = drivers::gpio::LineConfig{to_unsigned(section.integer("status_line", 0, 1023)), false};
  }
  gpio.valve_enable.active_low = section.boolean_or("valve_enable_active_low", gpio.valve_enable.active_low);
  gpio.estop.active_low = section.boolean_or("estop_active_low", gpio.estop.active_low);
  gpio.estop_pull_up = section.boolean_or("estop_pull_up", gpio.estop_pull_up);
  if (gpio.estop.offset == gpio.valve_enable.offset)
    section.fail("estop_line", "is the same line as valve_enable_line");
  if (gpio.status_led &&
      (gpio.status_led->offset == gpio.valve_enable.offset || gpio.status_led->offset == gpio.estop.offset)) {
    section.fail("status_line", "is already used by valve_enable_line or estop_line");
  }
  section.reject_unknown_keys();
  return gpio;
}

LimitsConfig parse_limits(SectionReader& section) {
  LimitsConfig limits;
  limits.p_max_kpa = section.number_or_array("p_max_kpa", 0.0, 1000.0);
  limits.rate_limit_kpa_per_s = section.number("rate_limit_kpa_per_s", 1.0, 1e6);
  limits.p_trip_kpa = section.number("p_trip_kpa", 0.0, 1000.0);
  limits.stroke_min_mm = section.number_or("stroke_min_mm", -3.0, -100.0, 0.0);
  limits.stroke_max_mm = section.number("stroke_max_mm", 0.0, 100.0);
  limits.persistence_periods = to_int(section.integer_or("persistence_periods", 3, 1, 1000));
  limits.self_test_timeout_s = section.number_or("self_test_timeout_s", 2.0, 0.1, kMaxSelfTestTimeoutS);
  limits.saturation_warn_s = section.number_or("saturation_warn_s", 5.0, 0.0, 86400.0);
  limits.saturation_fault_s = section.number_or("saturation_fault_s", 0.0, 0.0, 86400.0);
  for (const double p_max : limits.p_max_kpa) {
    if (limits.p_trip_kpa <= p_max) {
      section.fail("p_trip_kpa",
                   "must be above every p_max_kpa (the guard would trip on a saturated command)");
    }
  }
  section.reject_unknown_keys();
  return limits;
}

TelemetryConfig parse_telemetry(SectionReader& section) {
  TelemetryConfig telemetry;
  telemetry.file = section.string_or("file", "");
  telemetry.every = to_int(section.integer_or("every", 1, 1, 10000));
  telemetry.rotate_mib = to_int(section.integer_or("rotate_mib", 0, 0, 1 << 20));
  telemetry.rotate_s = section.number_or("rotate_s", 0.0, 0.0, 366.0 * 86400.0);
  if (telemetry.rotate_mib != 0 && telemetry.rotate_s != 0.0)
    section.fail("rotate_s", "give rotate_mib or rotate_s, not both");
  telemetry.zstd = section.choice_or("compress", "none", {"none", "zstd"}) == "zstd";
  section.reject_unknown_keys();
  return telemetry;
}

SocketConfig parse_socket(SectionReader& section) {
  SocketConfig socket;
  socket.path = section.string("path");
  // sockaddr_un::sun_path holds 108 bytes including the terminator.
  if (socket.path.empty() || socket.path.size() > 107) section.fail("path", "must be 1 to 107 characters");
  socket.mode = to_int(section.integer_or("mode", 0660, 0, 0777));
  // Group `rispa` is the operators (full control of the rig); nobody else may connect.
  if ((socket.mode & 0007) != 0) section.fail("mode", "must give \"other\" no access (at most 0o770)");
  if ((socket.mode & 0600) != 0600)
    section.fail("mode", "must let the owner read and write (at least 0o600)");
  socket.max_request_bytes = section.integer_or("max_request_bytes", 65536, 64, kMaxRequestBytes);
  socket.idle_timeout_s = to_int(section.integer_or("idle_timeout_s", 60, 1, 86400));
  section.reject_unknown_keys();
  return socket;
}

ProgramSpec parse_program_spec(SectionReader& section, std::size_t channel_count) {
  ProgramSpec spec;
  const std::string type = section.choice_or(
      "type", "none", {"none", "regulation", "peristalsis", "preset", "trajectory", "stream", "identify"});
  spec.on_end =
      section.choice_or("on_end", "hold", {"hold", "idle"}) == "hold" ? ProgramEnd::hold : ProgramEnd::idle;
  spec.duration_s = section.number_or("duration_s", 0.0, 0.0, 1e7);
  const auto per_channel = [&](std::string_view key, std::vector<double> values) {
    if (values.size() == 1) values.assign(channel_count, values.front());
    if (values.size() != channel_count) {
      section.fail(key, "has " + std::to_string(values.size()) + " values for " +
                            std::to_string(channel_count) + " HCS (give one value or one per HCS)");
    }
    return values;
  };
  if (type == "none") {
    spec.kind = ProgramKind::none;
  } else if (type == "regulation") {
    spec.kind = ProgramKind::regulation;
    spec.target_mm = per_channel("target_mm", section.number_or_array("target_mm", 0.0, 100.0));
    spec.time_s = section.number("time_s", 0.05, 600.0);
    spec.paced = section.choice_or("shape", "finite_time", {"finite_time", "paced"}) == "paced";
  } else if (type == "peristalsis") {
    spec.kind = ProgramKind::peristalsis;
    // Experimenters' units beside SI ones: contractions per minute, and the occlusion of the ring's lumen.
    const auto one_of = [&](std::string_view first, std::string_view second) {
      if (section.has(first) && section.has(second)) {
        section.fail(second, "give " + std::string(first) + " or " + std::string(second) + ", not both");
      }
      return section.has(second);
    };
    if (one_of("frequency_hz", "frequency_cpm")) {
      spec.frequency_hz = section.number("frequency_cpm", 0.06, 300.0) / 60.0;
    } else {
      spec.frequency_hz = section.number("frequency_hz", 0.001, 5.0);
    }
    if (one_of("amplitude_mm", "occlusion_pct")) {
      spec.occlusion_pct = section.number("occlusion_pct", 0.0, 100.0);
    } else {
      spec.amplitude_mm = section.number("amplitude_mm", 0.0, 100.0);
    }
    spec.offset_mm = section.number_or("offset_mm", 0.0, 0.0, 100.0);
    spec.symmetric = section.choice_or("pattern", "travelling", {"travelling", "symmetric"}) == "symmetric";
    spec.ramp_s = section.number_or("ramp_s", 0.0, 0.0, 600.0);
  } else if (type == "preset") {
    spec.kind = ProgramKind::preset;
    spec.preset = required_choice(section, "name", {"normal", "dumping", "gastroparesis", "dyspepsia"});
  } else if (type == "trajectory") {
    spec.kind = ProgramKind::trajectory;
    spec.trajectory_file = section.string("file");
  } else if (type == "identify") {
    // Open loop, vented at the end whatever on_end says: nothing holds the ring without a controller.
    spec.kind = ProgramKind::identify;
    spec.identify_hcs =
        static_cast<std::size_t>(section.integer_or("hcs", 0, 0, static_cast<int64_t>(channel_count)));
    spec.on_end = ProgramEnd::idle;
  } else {
    spec.kind = ProgramKind::stream;
  }
  return spec;
}

ProgramConfig parse_program(SectionReader& section, std::size_t channel_count) {
  ProgramConfig program;
  program.arm_at_start = section.boolean_or("arm_at_start", false);
  program.trajectory_max_mib = to_int(section.integer_or("trajectory_max_mib", 256, 1, 4096));
  program.spec = parse_program_spec(section, channel_count);
  section.reject_unknown_keys();
  return program;
}

ProtocolConfig parse_protocol_section(SectionReader& section) {
  ProtocolConfig protocol;
  protocol.file = section.string("file");
  if (protocol.file.empty()) section.fail("file", "must name a protocol file");
  section.reject_unknown_keys();
  return protocol;
}

const char* to_string(ProgramKind kind) noexcept {
  switch (kind) {
    case ProgramKind::none:
      return "none";
    case ProgramKind::regulation:
      return "regulation";
    case ProgramKind::peristalsis:
      return "peristalsis";
    case ProgramKind::preset:
      return "preset";
    case ProgramKind::trajectory:
      return "trajectory";
    case ProgramKind::stream:
      return "stream";
    case ProgramKind::rest:
      return "rest";
    case ProgramKind::hold:
      return "hold";
    case ProgramKind::identify:
      return "identify";
  }
  return "?";
}

const char* to_string(Backend backend) noexcept {
  return backend == Backend::linux_drivers ? "linux" : "sim";
}

}  // namespace rispa::daemon
