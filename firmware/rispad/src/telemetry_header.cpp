#include "rispa/daemon/telemetry_header.hpp"

#include <nettle/sha2.h>

#include <array>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "rispa/daemon/build_info.hpp"

namespace rispa::daemon {
namespace {

// "key = value" lines; numbers in the shortest form that reads back exactly (std::to_chars), a TOML value.
class Lines {
 public:
  void number(const std::string& key, double value) {
    std::array<char, 40> text{};
    const auto result = std::to_chars(text.data(), text.data() + text.size(), value);
    raw(key, std::string(text.data(), result.ptr));
  }
  void integer(const std::string& key, long long value) { raw(key, std::to_string(value)); }
  void boolean(const std::string& key, bool value) { raw(key, value ? "true" : "false"); }
  void text(const std::string& key, const std::string& value) { raw(key, quoted(value)); }
  void comment(const std::string& line) { out_ += "# " + line + '\n'; }
  [[nodiscard]] std::string take() { return std::move(out_); }

 private:
  void raw(const std::string& key, const std::string& value) { out_ += "# " + key + " = " + value + '\n'; }

  // A TOML basic string: quotes, backslashes and control characters escaped, so one value stays one line.
  static std::string quoted(const std::string& value) {
    std::string out = "\"";
    for (const char c : value) {
      if (c == '"' || c == '\\') {
        out += '\\';
        out += c;
      } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
        std::array<char, 8> escape{};
        std::snprintf(escape.data(), escape.size(), "\\u%04x",
                      static_cast<unsigned>(static_cast<unsigned char>(c)));
        out += escape.data();
      } else {
        out += c;
      }
    }
    return out + '"';
  }

  std::string out_;
};

std::string absolute(const std::string& path) {
  std::error_code error;
  const std::filesystem::path full = std::filesystem::absolute(path, error);
  return error ? path : full.lexically_normal().string();
}

void hcs_parameters(Lines& lines, const std::string& section, const model::RingParameters& parameters) {
  lines.integer(section + ".ring_count", static_cast<long long>(parameters.ring_count));
  for (std::size_t i = 0; i < parameters.hcs.size(); ++i) {
    const std::string prefix = section + ".hcs" + std::to_string(i + 1) + ".";
    for (const auto& member : model::kHcsParameterMembers) {
      lines.number(prefix + std::string(member.key), parameters.hcs[i].*member.field);
    }
  }
}

void plant_realism(Lines& lines, const model::PlantRealism& r) {
  lines.number("plant.regulator_time_constant_s", r.regulator_time_constant_s);
  lines.number("plant.dac_full_scale_pa", r.dac_full_scale_pa);
  lines.integer("plant.dac_bits", r.dac_bits);
  lines.number("plant.sensor_noise_counts", r.sensor_noise_counts);
  lines.integer("plant.seed", static_cast<long long>(r.seed));
  lines.number("plant.integration_step_s", r.integration_step_s);
  lines.number("plant.sensor.scale_counts_m2", r.sensor.scale_counts_m2);
  lines.number("plant.sensor.offset_m", r.sensor.offset_m);
  lines.number("plant.sensor.baseline_counts", r.sensor.baseline_counts);
  lines.number("plant.sensor.rest_distance_m", r.sensor.rest_distance_m);
  for (std::size_t i = 0; i < r.hcs.size(); ++i) {
    const std::string prefix = "plant.hcs" + std::to_string(i + 1) + ".";
    lines.number(prefix + "sensor_gain", r.hcs[i].sensor_gain);
    lines.number(prefix + "sensor_offset_mm", r.hcs[i].sensor_offset_m * 1e3);
  }
}

void controller(Lines& lines, const control::ControllerConfig& c) {
  lines.text("controller.mode", c.mode == control::ControlMode::sdre ? "sdre" : "fh_sdre");
  lines.number("controller.q_r", c.q_r);
  lines.number("controller.q_v", c.q_v);
  lines.number("controller.q_theta", c.q_theta);
  lines.number("controller.q_omega", c.q_omega);
  lines.number("controller.r", c.r);
  lines.number("controller.f", c.f);
  lines.number("controller.f_v", c.f_v);
  lines.number("controller.horizon_s", c.horizon_s);
  lines.number("controller.sample_period_s", c.sample_period_s);
  lines.text("controller.periodic_terminal",
             c.periodic_terminal == control::PeriodicTerminal::weight_f ? "weight_f" : "cost_to_go");
  lines.boolean("controller.preview", c.preview);
  lines.boolean("controller.saturation_aware", c.saturation_aware);
  lines.number("controller.grid_r_min_m", c.grid_r_min_m);
  lines.number("controller.grid_r_max_m", c.grid_r_max_m);
  lines.integer("controller.grid_points", c.grid_points);
  lines.number("controller.kf_sensor_noise_m", c.kf_sensor_noise_m);
  lines.number("controller.kf_position_noise_m", c.kf_position_noise_m);
  lines.number("controller.kf_velocity_noise_m_s", c.kf_velocity_noise_m_s);
  lines.number("controller.kf_pressure_noise_pa", c.kf_pressure_noise_pa);
  lines.number("controller.kf_disturbance_walk_pa", c.kf_disturbance_walk_pa);
  lines.number("controller.pressure_min_pa", c.pressure_min_pa);
  lines.number("controller.pressure_max_pa", c.pressure_max_pa);
}

// The program's own keys, as [program] names them.
void program(Lines& lines, const std::string& prefix, const ProgramSpec& spec) {
  lines.text(prefix + "type", to_string(spec.kind));
  switch (spec.kind) {
    case ProgramKind::regulation:
      for (std::size_t i = 0; i < spec.target_mm.size(); ++i) {
        lines.number(prefix + "target_mm" + std::to_string(i + 1), spec.target_mm[i]);
      }
      lines.number(prefix + "time_s", spec.time_s);
      lines.text(prefix + "shape", spec.paced ? "paced" : "finite_time");
      break;
    case ProgramKind::peristalsis:
      lines.number(prefix + "frequency_hz", spec.frequency_hz);
      if (spec.occlusion_pct)
        lines.number(prefix + "occlusion_pct", *spec.occlusion_pct);
      else
        lines.number(prefix + "amplitude_mm", spec.amplitude_mm);
      lines.number(prefix + "offset_mm", spec.offset_mm);
      lines.text(prefix + "pattern", spec.symmetric ? "symmetric" : "travelling");
      lines.number(prefix + "ramp_s", spec.ramp_s);
      break;
    case ProgramKind::preset:
      lines.text(prefix + "name", spec.preset);
      break;
    case ProgramKind::trajectory:
      lines.text(prefix + "file", absolute(spec.trajectory_file));
      lines.text(prefix + "file_sha256", sha256_file_hex(spec.trajectory_file));
      break;
    case ProgramKind::identify:
      lines.integer(prefix + "hcs", static_cast<long long>(spec.identify_hcs));
      break;
    case ProgramKind::none:
    case ProgramKind::stream:
    case ProgramKind::rest:
    case ProgramKind::hold:
      break;
  }
  if (spec.kind != ProgramKind::none) {
    lines.text(prefix + "on_end", spec.on_end == ProgramEnd::idle ? "idle" : "hold");
    lines.number(prefix + "duration_s", spec.duration_s);
  }
}

void protocol(Lines& lines, const Protocol& p) {
  lines.text("protocol.file", absolute(p.file));
  lines.text("protocol.sha256", sha256_file_hex(p.file));
  lines.integer("protocol.phases", static_cast<long long>(p.phases.size()));
  for (std::size_t i = 0; i < p.phases.size(); ++i) {
    const ProtocolPhase& phase = p.phases[i];
    const std::string prefix = "protocol.phase" + std::to_string(i + 1) + ".";
    lines.text(prefix + "name", phase.name);
    if (phase.until_end)
      lines.text(prefix + "until", "end");
    else
      lines.number(prefix + "duration_s", phase.duration_s);
    lines.integer(prefix + "repeat", phase.repeat);
    lines.boolean(prefix + "from_rest", phase.from_rest);
    program(lines, prefix + "program.", phase.spec);
  }
}

}  // namespace

std::string sha256_file_hex(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "unreadable";
  sha256_ctx context{};
  sha256_init(&context);
  std::array<char, 65536> buffer{};
  while (in) {
    in.read(buffer.data(), buffer.size());
    const auto n = static_cast<std::size_t>(in.gcount());
    // nettle takes bytes as uint8_t, std::ifstream reads char.
    // NOLINTNEXTLINE(cppcoreguidelines-pro-type-reinterpret-cast)
    if (n > 0) sha256_update(&context, n, reinterpret_cast<const std::uint8_t*>(buffer.data()));
  }
  if (in.bad()) return "unreadable";
  std::array<std::uint8_t, SHA256_DIGEST_SIZE> digest{};
  sha256_digest(&context, digest.size(), digest.data());
  std::string hex;
  for (const std::uint8_t value : digest) {
    std::array<char, 3> byte{};
    std::snprintf(byte.data(), byte.size(), "%02x", static_cast<unsigned>(value));
    hex += byte.data();
  }
  return hex;
}

std::string telemetry_preamble(const Configuration& configuration, const RunDescription& run) {
  Lines lines;
  lines.comment("rispad telemetry: lines starting with '#' say how this file was made (key = TOML value);");
  lines.comment("the first other line names the columns (firmware/rispad/README.md, \"Telemetry CSV\").");
  lines.text("firmware.version", build_info::kVersion);
  lines.text("firmware.commit", build_info::kCommit);
  lines.text("config.file", absolute(configuration.path));
  lines.text("config.sha256", sha256_file_hex(configuration.path));
  const DaemonSections& daemon = configuration.daemon;
  lines.text("backend", to_string(daemon.backend));
  lines.boolean("run.virtual_time", run.virtual_time);
  lines.number("run.duration_s", run.duration_s);
  lines.integer("loop.period_ns", static_cast<long long>(daemon.loop.period_ns));
  lines.integer("telemetry.every", daemon.telemetry.every);
  for (std::size_t i = 0; i < daemon.limits.p_max_kpa.size(); ++i) {
    lines.number("limits.p_max_kpa" + std::to_string(i + 1), daemon.limits.p_max_kpa[i]);
  }
  hcs_parameters(lines, "model", configuration.model);
  if (configuration.plant) {
    hcs_parameters(lines, "plant", configuration.plant->parameters);
    plant_realism(lines, configuration.plant->realism);
  }
  controller(lines, configuration.controller);
  if (run.protocol != nullptr)
    protocol(lines, *run.protocol);
  else if (run.program != nullptr)
    program(lines, "program.", *run.program);
  return lines.take();
}

}  // namespace rispa::daemon
