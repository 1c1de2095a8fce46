#include "rispa/daemon/command_handler.hpp"

#include <thread>

#include "rispa/daemon/program_request.hpp"

namespace rispa::daemon {
namespace {

nlohmann::json fault_list(FaultMask mask) {
  nlohmann::json list = nlohmann::json::array();
  for (uint32_t i = 0; i < 32; ++i) {
    if ((mask >> i) & 1U) list.push_back(fault_name(static_cast<Fault>(FaultMask{1} << i)));
  }
  return list;
}

}  // namespace

DaemonCommands::DaemonCommands(const Configuration& configuration, Mailbox& mailbox, const PublishedStatus& status,
                               std::function<nlohmann::json()> status_extra, std::function<nlohmann::json()> stats,
                               std::chrono::milliseconds answer_timeout)
    : configuration_(configuration),
      mailbox_(mailbox),
      status_(status),
      status_extra_(std::move(status_extra)),
      stats_(std::move(stats)),
      answer_timeout_(answer_timeout),
      builder_(configuration),
      loaded_spec_(configuration.daemon.program.spec) {}

std::vector<double> DaemonCommands::published(const std::array<Relaxed<double>, kMaxHcs>& values) const {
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
  reply["position_mm"] = published(status_.position_mm);
  reply["estimate_mm"] = published(status_.estimate_mm);
  reply["command_kpa"] = published(status_.command_kpa);
  reply["pressure_kpa"] = published(status_.pressure_kpa);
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

nlohmann::json DaemonCommands::arm() {
  const State state = status_.state.get();
  if (state != State::idle && state != State::hold) {
    nlohmann::json reply = service::error_reply(to_string(Refusal::wrong_state));
    reply["state"] = to_string(state);
    return reply;
  }
  // A regulation starts where the ring is now, so it is rebuilt from the measured positions.
  if (loaded_spec_.kind == ProgramKind::regulation) {
    mailbox_.post_program(builder_.build(loaded_spec_, published(status_.position_mm)));
  }
  return post(Request::arm);
}

nlohmann::json DaemonCommands::load_program(const nlohmann::json& request) {
  const ProgramSpec spec = program_spec_from_json(request, configuration_.hcs_count(), "request");
  const State state = status_.state.get();
  // While actuating the new program starts from the current reference; otherwise from the ring.
  const auto start = is_actuating(state) ? published(status_.reference_mm) : published(status_.position_mm);
  mailbox_.post_program(builder_.build(spec, start));
  loaded_spec_ = spec;
  return {{"ok", true}, {"program", to_string(spec.kind)}, {"state", to_string(state)},
          {"switched", is_actuating(state)}};
}

nlohmann::json DaemonCommands::stream(const nlohmann::json& request) {
  if (!request.contains("z_mm") || !request["z_mm"].is_array()) return service::error_reply("stream needs z_mm: [..]");
  std::vector<double> target;
  for (const auto& value : request["z_mm"]) {
    if (!value.is_number()) return service::error_reply("z_mm holds numbers (mm)");
    target.push_back(value.get<double>());
  }
  const std::size_t n = configuration_.hcs_count();
  if (target.size() == 1) target.assign(n, target.front());
  if (target.size() != n) return service::error_reply("z_mm needs 1 or " + std::to_string(n) + " values");
  if (auto problem = outside_stroke(target, configuration_.model)) return service::error_reply("z_mm: " + *problem);
  const double time_s = request.value("time_s", 0.5);
  if (!(time_s >= 0.05 && time_s <= 60.0)) return service::error_reply("time_s lies in [0.05, 60]");
  for (const auto& [key, value] : request.items()) {
    if (key != "cmd" && key != "z_mm" && key != "time_s") return service::error_reply("unknown key '" + key + "'");
  }
  const State state = status_.state.get();
  const auto from = is_actuating(state) ? published(status_.reference_mm) : published(status_.position_mm);
  mailbox_.post_program(builder_.transition(from, target, time_s, ProgramKind::stream));
  loaded_spec_ = ProgramSpec{};
  loaded_spec_.kind = ProgramKind::stream;
  return {{"ok", true}, {"state", to_string(state)}, {"z_mm", target}};
}

nlohmann::json DaemonCommands::stop() {
  const State state = status_.state.get();
  if (state != State::running) {
    nlohmann::json reply = service::error_reply("no program is running");
    reply["state"] = to_string(state);
    return reply;
  }
  // Hold where the reference is now: a short transition to itself, then held.
  const auto here = published(status_.reference_mm);
  auto program = builder_.transition(here, here, 0.2, status_.program_kind.get());
  program->enter_hold = true;
  mailbox_.post_program(std::move(program));
  return {{"ok", true}, {"state", "hold"}};
}

nlohmann::json DaemonCommands::handle(const std::string& cmd, const nlohmann::json& request) {
  const std::lock_guard lock(mutex_);
  mailbox_.collect_retired();
  if (cmd == "status") return status();
  if (cmd == "stats") return stats_ ? stats_() : nlohmann::json::object();
  if (cmd == "arm") return arm();
  if (cmd == "disarm") return post(Request::disarm);
  if (cmd == "reset") return post(Request::reset);
  if (cmd == "program") return load_program(request);
  if (cmd == "stream") return stream(request);
  if (cmd == "stop") return stop();
  return service::error_reply("unknown command '" + cmd + "'");
}

}  // namespace rispa::daemon
