#include "rispa/daemon/protocol.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>

#include "rispa/config/section_reader.hpp"
#include "rispa/daemon/program.hpp"
#include "rispa/daemon/section_parsers.hpp"

namespace rispa::daemon {
namespace {

using config::SectionReader;

const std::vector<std::string> kPhaseTypes = {"peristalsis", "preset", "regulation", "trajectory",
                                              "stream",      "rest",   "hold"};

std::string type_list() {
  std::string list;
  for (const auto& type : kPhaseTypes) list += (list.empty() ? "" : ", ") + type;
  return list;
}

// The builder's problems read "program.<key>: message"; a trajectory file's own errors name no key.
void fail_with_program_problem(const SectionReader& phase, const ProgramSpec& spec, const std::string& what) {
  constexpr std::string_view prefix = "program.";
  const auto colon = what.find(": ");
  if (what.starts_with(prefix) && colon != std::string::npos) {
    phase.fail(what.substr(prefix.size(), colon - prefix.size()), what.substr(colon + 2));
  }
  phase.fail(spec.kind == ProgramKind::trajectory ? "file" : "type", what);
}

// A preset phase names its preset with `preset` (`name` is the phase's): moved to where [program]'s parser
// reads it (a moved TOML node keeps its line), and its errors named by `preset` again.
void move_preset_name(SectionReader& section, toml::table& table) {
  toml::node* preset = table.get("preset");
  if (preset == nullptr) section.fail("preset", "required key is missing (the preset's name)");
  if (!preset->is_string()) section.fail("preset", "expected a string");
  table.insert_or_assign("name", std::move(*preset->as_string()));
  table.erase("preset");
}

ProgramSpec parse_phase_program(SectionReader& section, std::size_t hcs_count, bool preset) {
  try {
    return parse_program_spec(section, hcs_count);
  } catch (const config::ConfigError& error) {
    if (!preset || error.key() != section.key_path("name")) throw;
    const std::string what = error.what();
    const auto key = what.find("': ");
    throw config::ConfigError(error.file(), error.line(), section.key_path("preset"),
                              key == std::string::npos ? what : what.substr(key + 3));
  }
}

ProtocolPhase read_phase(SectionReader& section, toml::table& table, const Configuration& configuration,
                         const std::string& directory) {
  ProtocolPhase phase;
  phase.line = section.line();
  phase.name = section.string("name");
  if (phase.name.empty() || phase.name.size() > 64) section.fail("name", "must be 1 to 64 characters");
  const std::string type = section.string("type");
  if (std::find(kPhaseTypes.begin(), kPhaseTypes.end(), type) == kPhaseTypes.end()) {
    section.fail("type", "unknown phase type (one of " + type_list() + ")");
  }
  if (section.has("on_end"))
    section.fail("on_end", "is not a phase key: a protocol ends as [program] on_end says");
  if (section.has("until")) {
    if (section.string("until") != "end") section.fail("until", "must be \"end\" (the program's own end)");
    if (section.has("duration_s")) section.fail("until", "give duration_s or until = \"end\", not both");
    phase.until_end = true;
  } else if (!section.has("duration_s")) {
    section.fail("duration_s", "required key is missing (or until = \"end\" for a program that ends)");
  } else {
    phase.duration_s = section.number("duration_s", -1e300, 1e300);
    if (!(phase.duration_s > 0.0)) section.fail("duration_s", "must be positive (s)");
  }
  phase.repeat = static_cast<int>(section.integer_or("repeat", 1, 1, kMaxPhaseRepeat));
  phase.from_rest = section.boolean_or("from_rest", false);
  if (type == "rest" || type == "hold") {
    phase.spec.kind = type == "rest" ? ProgramKind::rest : ProgramKind::hold;
    if (phase.until_end) section.fail("until", "a " + type + " phase never ends by itself: give duration_s");
    section.reject_unknown_keys();
    return phase;
  }
  // The same keys and limits as [program] and `rispactl program` (duration_s is the phase's own).
  if (type == "preset") move_preset_name(section, table);
  phase.spec = parse_phase_program(section, configuration.hcs_count(), type == "preset");
  section.reject_unknown_keys();
  if (phase.spec.kind == ProgramKind::trajectory &&
      std::filesystem::path(phase.spec.trajectory_file).is_relative()) {
    phase.spec.trajectory_file = (std::filesystem::path(directory) / phase.spec.trajectory_file).string();
  }
  phase.spec.duration_s = 0.0;  // the runner sets it: the phase's end
  double own_duration_s = 0.0;
  try {
    own_duration_s = ProgramBuilder(configuration).validate(phase.spec);
  } catch (const config::ConfigError&) {
    throw;
  } catch (const std::exception& error) {
    fail_with_program_problem(section, phase.spec, error.what());
  }
  if (phase.until_end) {
    if (!std::isfinite(own_duration_s)) {
      section.fail("until", "a " + type + " program never ends by itself: give duration_s");
    }
    phase.duration_s = own_duration_s;
  }
  return phase;
}

}  // namespace

double Protocol::total_s() const noexcept {
  return std::accumulate(phases.begin(), phases.end(), 0.0,
                         [](double sum, const ProtocolPhase& phase) { return sum + phase.total_s(); });
}

Protocol load_protocol(const std::string& path, const Configuration& configuration) {
  // A FIFO or a device would block the reader (the socket's worker thread): regular files only, and small.
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    throw config::ConfigError(path, 0, "",
                              std::filesystem::exists(path, error) ? "not a regular file" : "no such file");
  }
  if (std::filesystem::file_size(path, error) > kMaxProtocolBytes) {
    throw config::ConfigError(path, 0, "", "larger than " + std::to_string(kMaxProtocolBytes >> 10) + " KiB");
  }
  toml::table table = config::parse_file(path);
  SectionReader root(table, path, "");
  Protocol protocol;
  protocol.file = path;
  const std::string directory = std::filesystem::path(path).parent_path().string();
  std::vector<SectionReader> phases = root.table_array("phase");
  root.reject_unknown_keys();
  if (phases.empty()) throw config::ConfigError(path, 1, "phase", "a protocol needs at least one [[phase]]");
  if (phases.size() > kMaxProtocolPhases) {
    root.fail("phase", "at most " + std::to_string(kMaxProtocolPhases) + " phases");
  }
  toml::array& tables = *table.get_as<toml::array>("phase");  // table_array() checked it
  for (std::size_t i = 0; i < phases.size(); ++i) {
    protocol.phases.push_back(read_phase(phases[i], *tables.get(i)->as_table(), configuration, directory));
  }
  return protocol;
}

}  // namespace rispa::daemon
