#include "rispa/daemon/command_handler.hpp"

#include <array>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "rispa/config/bounded_text.hpp"
#include "rispa/config/section_reader.hpp"
#include "rispa/daemon/inject_command.hpp"
#include "rispa/daemon/program_request.hpp"
#include "rispa/daemon/protocol.hpp"

namespace rispa::daemon {
namespace {

nlohmann::json fault_list(FaultMask mask) {
  nlohmann::json list = nlohmann::json::array();
  for (uint32_t i = 0; i < 32; ++i) {
    if (((mask >> i) & 1U) != 0) list.push_back(fault_name(static_cast<Fault>(FaultMask{1} << i)));
  }
  return list;
}

}  // namespace

DaemonCommands::DaemonCommands(const Configuration& configuration, Mailbox& mailbox,
                               const PublishedStatus& status, std::function<nlohmann::json()> status_extra,
                               std::function<nlohmann::json()> stats,
                               std::chrono::milliseconds answer_timeout)
    : configuration_(configuration),
      mailbox_(mailbox),
      status_(status),
      status_extra_(std::move(status_extra)),
      stats_(std::move(stats)),
      answer_timeout_(answer_timeout),
      builder_(configuration),
      loaded_spec_(configuration.daemon.program.spec) {
  ProtocolRunner::Hooks hooks;
  hooks.request = [this](Request request) { return post(request); };
  hooks.log = [this](const std::string& line) {
    if (log_) log_(line);
  };
  protocols_ = std::make_unique<ProtocolRunner>(configuration, mailbox, status, mutex_, operator_stops_,
                                                std::move(hooks));
}

std::vector<double> DaemonCommands::published(const std::array<Published<double>, kMaxHcs>& values) const {
  std::vector<double> out;
  for (std::size_t i = 0; i < configuration_.hcs_count(); ++i) out.push_back(values[i].get());
  return out;
}

nlohmann::json DaemonCommands::status() const {
  nlohmann::json reply;
  reply["state"] = to_string(status_.state.get());
  reply["backend"] = to_string(configuration_.daemon.backend);
  const FaultMask faults = status_.faults.get();
  reply["faults"] = fault_list(faults);
  if (faults != 0) {
    nlohmann::json reason;
    reason["fault"] = first_fault_name(status_.first_fault.get());
    reason["hcs"] = status_.fault_channel.get();
    reason["value"] = status_.fault_value.get();
    reason["t_s"] = status_.fault_time_s.get();
    reply["reason"] = reason;
  }
  if (status_.state.get() == State::self_test) reply["waiting_for"] = fault_list(status_.unhealthy.get());
  reply["t_s"] = status_.time_s.get();
  reply["ticks"] = status_.ticks.get();
  reply["program"] = {{"type", to_string(status_.program_kind.get())},
                      {"loaded", status_.program_loaded.get()},
                      {"t_s", status_.program_time_s.get()}};
  reply["valve_enable"] = status_.valve_enable.get();
  reply["reference_mm"] = published(status_.reference_mm);
  reply["reference_requested_mm"] = published(status_.requested_mm);
  reply["position_mm"] = published(status_.position_mm);
  reply["estimate_mm"] = published(status_.estimate_mm);
  reply["command_kpa"] = published(status_.command_kpa);
  reply["pressure_kpa"] = published(status_.pressure_kpa);
  reply["saturated_s"] = published(status_.saturated_s);
  reply["saturated_for_s"] = published(status_.saturated_for_s);
  reply["protocol"] = protocols_->status();
  if (configuration_.model_in_use) {
    const auto [file, reloads] = configuration_.model_in_use->source();
    reply["model"] = {{"file", file}, {"reloads", reloads}};
  }
  if (status_extra_) reply.update(status_extra_());
  return reply;
}

nlohmann::json DaemonCommands::post(Request request) {
  const uint64_t sequence = mailbox_.post(request);
  const auto deadline = std::chrono::steady_clock::now() + answer_timeout_;
  while (!mailbox_.acknowledged(sequence)) {
    if (status_.finished.get() || std::chrono::steady_clock::now() > deadline) {
      return service::error_reply(to_string(Refusal::busy));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const Refusal refusal = mailbox_.last_refusal();
  if (refusal != Refusal::none) {
    nlohmann::json reply = service::error_reply(to_string(refusal));
    reply["state"] = to_string(status_.state.get());
    return reply;
  }
  return {{"ok", true}, {"state", to_string(status_.state.get())}};
}

// A stop or disarm is the operator's last word: a program, stream or arm requested before it but
// still being built when it arrives is dropped, so nothing starts moving after the operator stopped.
// The check and the hand-over happen under mutex_, which stop/disarm hold while counting themselves.
bool DaemonCommands::overtaken(uint64_t stops_seen) const {
  return operator_stops_.load(std::memory_order_relaxed) != stops_seen;
}

nlohmann::json DaemonCommands::overtaken_reply() const {
  nlohmann::json reply = service::error_reply("cancelled: a stop or disarm arrived while it was being built");
  reply["state"] = to_string(status_.state.get());
  return reply;
}

service::CommandResult DaemonCommands::later(std::function<nlohmann::json(uint64_t stops_seen)> work) {
  const uint64_t stops_seen = operator_stops_.load(std::memory_order_relaxed);
  return service::CommandResult::later([work = std::move(work), stops_seen] { return work(stops_seen); });
}

nlohmann::json DaemonCommands::stopped_by_operator(nlohmann::json reply) {
  operator_stops_.fetch_add(1, std::memory_order_relaxed);
  // A stop or disarm ends a protocol too (its reply does not wait for that).
  (void)protocols_->command(ProtocolCommand::operator_stopped, std::nullopt, operator_stops_.load());
  return reply;
}

service::CommandResult DaemonCommands::arm() {
  // A protocol loaded at start is armed like a program; a running or paused one owns arming (resume).
  if (!protocols_->waiting_for_arm()) {
    if (auto refused = protocol_owns_programs()) return *refused;
  }
  return later([this](uint64_t stops_seen) {
    const State state = status_.state.get();
    if (state != State::idle && state != State::hold) {
      nlohmann::json reply = service::error_reply(to_string(Refusal::wrong_state));
      reply["state"] = to_string(state);
      return reply;
    }
    // A regulation starts where the ring is now, so it is rebuilt from the measured positions (a
    // protocol's first phase, loaded at start, starts as loaded).
    std::unique_ptr<Program> rebuilt;
    if (loaded_spec_.kind == ProgramKind::regulation && !protocols_->active())
      rebuilt = builder_.build(loaded_spec_, published(status_.position_mm));
    const std::lock_guard lock(mutex_);
    if (overtaken(stops_seen)) return overtaken_reply();
    if (rebuilt) mailbox_.post_program(std::move(rebuilt));
    return post(Request::arm);
  });
}

std::optional<nlohmann::json> DaemonCommands::protocol_owns_programs() const {
  if (!protocols_->active()) return std::nullopt;
  nlohmann::json reply = service::error_reply("a protocol is running (rispactl protocol abort first)");
  reply["state"] = to_string(status_.state.get());
  return reply;
}

service::CommandResult DaemonCommands::protocol(const nlohmann::json& request) {
  for (const auto& [key, value] : request.items()) {
    if (key != "cmd" && key != "action" && key != "file")
      return service::error_reply("unknown key '" + config::bounded(key) + "'");
  }
  const auto action = request.find("action");
  if (action == request.end() || !action->is_string()) {
    return service::error_reply("protocol needs an action: start, pause, resume, skip, abort or check");
  }
  const std::string name = action->get<std::string>();
  const bool needs_file = name == "start" || name == "check";
  const auto file = request.find("file");
  if (needs_file != (file != request.end())) {
    return service::error_reply(needs_file ? "protocol " + name + " needs a file"
                                           : "only start and check take a file");
  }
  if (needs_file && (!file->is_string() || file->get<std::string>().empty()))
    return service::error_reply("file is a path");
  ProtocolCommand command = ProtocolCommand::pause;
  if (name == "resume") {
    command = ProtocolCommand::resume;
  } else if (name == "skip") {
    command = ProtocolCommand::skip;
  } else if (name == "abort") {
    command = ProtocolCommand::abort;
  } else if (name == "start") {
    command = ProtocolCommand::start;
  } else if (name != "pause" && name != "check") {
    return service::error_reply("unknown protocol action '" + config::bounded(name) + "'");
  }
  const std::string path = needs_file ? file->get<std::string>() : "";
  return later([this, name, path, command](uint64_t stops_seen) -> nlohmann::json {
    std::optional<Protocol> loaded;
    if (!path.empty()) {
      try {
        loaded = load_protocol(path, configuration_);  // reads the trajectory files: off the socket thread
      } catch (const config::ConfigError& problem) {
        return service::error_reply(problem.what());
      }
      if (name == "check") {
        nlohmann::json phases = nlohmann::json::array();
        for (const ProtocolPhase& phase : loaded->phases) {
          phases.push_back({{"name", phase.name},
                            {"type", to_string(phase.spec.kind)},
                            {"duration_s", phase.duration_s},
                            {"repeat", phase.repeat}});
        }
        return {{"ok", true}, {"file", path}, {"phases", phases}, {"duration_s", loaded->total_s()}};
      }
    }
    return protocols_->command(command, std::move(loaded), stops_seen).get();
  });
}

nlohmann::json DaemonCommands::mark(const nlohmann::json& request) {
  for (const auto& [key, value] : request.items()) {
    if (key != "cmd" && key != "text")
      return service::error_reply("unknown key '" + config::bounded(key) + "'");
  }
  const auto text = request.find("text");
  if (text == request.end() || !text->is_string()) return service::error_reply("mark needs a text");
  std::string clean;
  try {
    clean = marker_text(text->get<std::string>());
  } catch (const std::invalid_argument& problem) {
    return service::error_reply(problem.what());
  }
  const double t_s = status_.time_s.get();
  if (markers_ != nullptr) {
    const auto sequence = markers_->add(clean);
    if (!sequence) return service::error_reply("too many markers waiting for the telemetry writer");
    mailbox_.post_marker(*sequence);
  }
  std::array<char, 32> time{};
  std::snprintf(time.data(), time.size(), "%.3f", t_s);
  if (log_) log_(std::string("mark at t = ") + time.data() + " s: " + clean);
  return {{"ok", true}, {"t_s", t_s}, {"text", clean}, {"telemetry", markers_ != nullptr}};
}

service::CommandResult DaemonCommands::load_program(const nlohmann::json& request) {
  if (auto refused = protocol_owns_programs()) return *refused;
  ProgramSpec spec = program_spec_from_json(request, configuration_.hcs_count(), "request");
  return later([this, spec = std::move(spec)](uint64_t stops_seen) -> nlohmann::json {
    // While actuating the new program starts from the current reference; otherwise from the ring.
    const bool actuating = is_actuating(status_.state.get());
    const auto start = actuating ? published(status_.requested_mm) : published(status_.position_mm);
    auto program = builder_.build(spec, start);
    const std::lock_guard lock(mutex_);
    if (overtaken(stops_seen)) return overtaken_reply();
    mailbox_.post_program(std::move(program));
    loaded_spec_ = spec;
    const State state = status_.state.get();
    return {{"ok", true},
            {"program", to_string(spec.kind)},
            {"state", to_string(state)},
            {"switched", is_actuating(state)}};
  });
}

service::CommandResult DaemonCommands::stream(const nlohmann::json& request) {
  if (auto refused = protocol_owns_programs()) return *refused;
  for (const auto& [key, value] : request.items()) {
    if (key != "cmd" && key != "z_mm" && key != "time_s") {
      return service::error_reply("unknown key '" + config::bounded(key) + "'");
    }
  }
  const auto z_mm = request.find("z_mm");
  if (z_mm == request.end())
    return service::error_reply("stream needs z_mm: one value for all HCS or one per HCS (mm)");
  std::vector<double> target;
  for (const auto& value : z_mm->is_array() ? *z_mm : nlohmann::json::array({*z_mm})) {
    if (!value.is_number()) return service::error_reply("z_mm holds numbers (mm)");
    target.push_back(value.get<double>());
  }
  const std::size_t n = configuration_.hcs_count();
  if (target.size() == 1) target.assign(n, target.front());
  if (target.size() != n) return service::error_reply("z_mm needs 1 or " + std::to_string(n) + " values");
  if (auto problem = outside_stroke(target, configuration_.model))
    return service::error_reply("z_mm: " + *problem);
  const auto time = request.find("time_s");
  if (time != request.end() && !time->is_number()) return service::error_reply("time_s is a number (s)");
  const double time_s = time != request.end() ? time->get<double>() : 0.5;
  if (!(time_s >= 0.05 && time_s <= 60.0)) return service::error_reply("time_s lies in [0.05, 60]");
  return later([this, target = std::move(target), time_s](uint64_t stops_seen) -> nlohmann::json {
    const auto from =
        is_actuating(status_.state.get()) ? published(status_.requested_mm) : published(status_.position_mm);
    auto program = builder_.transition(from, target, time_s, ProgramKind::stream);
    const std::lock_guard lock(mutex_);
    if (overtaken(stops_seen)) return overtaken_reply();
    mailbox_.post_program(std::move(program));
    loaded_spec_ = ProgramSpec{};
    loaded_spec_.kind = ProgramKind::stream;
    return {{"ok", true}, {"state", to_string(status_.state.get())}, {"z_mm", target}};
  });
}

nlohmann::json DaemonCommands::stop() {
  const State state = status_.state.get();
  if (state != State::running) {
    nlohmann::json reply = service::error_reply("no program is running");
    reply["state"] = to_string(state);
    return reply;
  }
  // Hold where the reference is now: a short transition to itself, then held.
  const auto here = published(status_.requested_mm);
  auto program = builder_.transition(here, here, 0.2, status_.program_kind.get());
  program->enter_hold = true;
  mailbox_.post_program(std::move(program));
  return {{"ok", true}, {"state", "hold"}};
}

service::CommandResult DaemonCommands::handle(const std::string& cmd, const nlohmann::json& request) {
  const std::lock_guard lock(mutex_);
  if (cmd == "status") return status();
  if (cmd == "stats") return stats_ ? stats_() : nlohmann::json::object();
  if (cmd == "arm") return arm();
  if (cmd == "disarm") return stopped_by_operator(post(Request::disarm));
  if (cmd == "reset") return post(Request::reset);
  if (cmd == "program") return load_program(request);
  if (cmd == "stream") return stream(request);
  if (cmd == "stop") return stopped_by_operator(stop());
  if (cmd == "protocol") return protocol(request);
  if (cmd == "mark") return mark(request);
  if (cmd == "inject") return inject_command(request, sim_faults_, configuration_, status_, answer_timeout_);
  if (cmd == "calibrate") return calibrate_command(request, calibration_, configuration_, status_);
  if (cmd == "identify") return identify(request);
  if (cmd == "reload-model") return reload_model(request);
  return service::error_reply("unknown command '" + config::bounded(cmd) + "'");
}

}  // namespace rispa::daemon
