// The socket command "identify" (rispactl identify; firmware/rispad/README.md, "Commissioning"):
//   {"cmd":"identify","action":"info"}
//       -> the configuration's path, the loop period, each HCS's model in use (what the fit starts from),
//          the rig time per HCS.
//   {"cmd":"identify","action":"start","hcs":0}
//       -> builds and arms the identify program (every HCS in turn, or HCS N); refused unless rispad is idle
//          with no fault latched and no protocol running.
//   {"cmd":"identify","action":"collect","from":K}
//       -> the samples K.. collected so far (phase, t_s, command_kpa, position_mm), the state and, after a
//       fault,
//          its reason. The collection is done when the state is no longer running.
// The fit is not here: rispactl runs it on the collected record (identify_rig.hpp says why).

#include <filesystem>

#include "rispa/config/section_reader.hpp"
#include "rispa/control/excitation.hpp"
#include "rispa/daemon/command_handler.hpp"
#include "rispa/daemon/program_request.hpp"

namespace rispa::daemon {
namespace {

using service::error_reply;

// About 80 kB of JSON: well inside the server's output bound per client (256 KiB).
constexpr std::size_t kMaxSamplesPerReply = 1000;

std::string absolute_path(const std::string& path) {
  std::error_code error;
  const auto absolute = std::filesystem::absolute(path, error);
  return error ? path : absolute.lexically_normal().string();
}

nlohmann::json model_json(const model::RingParameters& model) {
  nlohmann::json hcs = nlohmann::json::array();
  for (std::size_t i = 0; i < model.hcs.size(); ++i) {
    nlohmann::json one = {{"index", i + 1}};
    for (const model::HcsParameterMember& member : model::kHcsParameterMembers)
      one[std::string(member.key)] = model.hcs[i].*member.field;
    hcs.push_back(std::move(one));
  }
  return hcs;
}

}  // namespace

std::optional<std::string> DaemonCommands::not_idle_and_healthy(const std::string& what) const {
  const State state = status_.state.get();
  if (state != State::idle) {
    return what + " runs only while rispad is idle and healthy (it is " + std::string(to_string(state)) + ")";
  }
  if (status_.faults.get() != 0) return what + " needs a healthy rig: clear the faults first";
  if (protocols_->active()) return what + " cannot run while a protocol runs (rispactl protocol abort first)";
  return std::nullopt;
}

service::CommandResult DaemonCommands::identify(const nlohmann::json& request) {
  if (identification_ == nullptr)
    return error_reply("identify: this rispad collects no identification record");
  const auto action = request.find("action");
  if (action == request.end() || !action->is_string())
    return error_reply("identify needs an action: info, start or collect");
  const auto [source, reloads] = configuration_.model_in_use->source();
  if (*action == "info") {
    return nlohmann::json{{"ok", true},
                          {"hcs", configuration_.hcs_count()},
                          {"config", absolute_path(configuration_.path)},
                          {"period_s", static_cast<double>(configuration_.daemon.loop.period_ns) * 1e-9},
                          {"per_hcs_s", control::Excitation::duration_s()},
                          {"model_source", source},
                          {"model", model_json(*configuration_.model_in_use->get())}};
  }
  if (*action == "collect") {
    // The state first: once it says the program has ended, every sample of it is counted already (the loop
    // records a period before it publishes the next period's state).
    nlohmann::json reply = status();
    const std::size_t collected = identification_->collected();
    const auto from_field = request.find("from");
    std::size_t from = 0;
    if (from_field != request.end()) {
      if (!from_field->is_number_unsigned()) return error_reply("identify collect: from is a sample index");
      from = std::min(from_field->get<std::size_t>(), collected);
    }
    const std::size_t to = std::min(collected, from + kMaxSamplesPerReply);
    nlohmann::json phase = nlohmann::json::array(), t_s = nlohmann::json::array(),
                   command = nlohmann::json::array(), position = nlohmann::json::array();
    for (std::size_t k = from; k < to; ++k) {
      const IdentificationSample& sample = identification_->sample(k);
      phase.push_back(sample.phase);
      t_s.push_back(sample.t_s);
      command.push_back(sample.command_kpa);
      position.push_back(sample.position_mm);
    }
    reply["ok"] = true;
    reply["from"] = from;
    reply["collected"] = collected;
    reply["samples"] = {{"phase", phase}, {"t_s", t_s}, {"command_kpa", command}, {"position_mm", position}};
    return reply;
  }
  if (*action != "start") return error_reply("identify: unknown action (info, start, collect)");
  nlohmann::json spec_request = {{"type", "identify"}};
  for (const auto& [key, value] : request.items()) {
    if (key == "hcs") {
      spec_request["hcs"] = value;
    } else if (key != "cmd" && key != "action") {
      return error_reply("identify start: unknown key (keys: action, hcs)");
    }
  }
  ProgramSpec spec;
  try {
    spec = program_spec_from_json(spec_request, configuration_.hcs_count(), "request");
  } catch (const config::ConfigError& problem) {
    return error_reply(std::string("identify start: ") + problem.what());
  }
  if (auto problem = not_idle_and_healthy("an identification")) {
    nlohmann::json reply = error_reply(*problem);
    reply["state"] = to_string(status_.state.get());
    return reply;
  }
  return later([this, spec](uint64_t stops_seen) -> nlohmann::json {
    auto program = builder_.build(spec, published(status_.position_mm));
    const double duration_s = program->end_s;
    const std::lock_guard lock(mutex_);
    if (overtaken(stops_seen)) return overtaken_reply();
    if (auto problem = not_idle_and_healthy("an identification")) return error_reply(*problem);
    identification_->open();
    mailbox_.post_program(std::move(program));
    loaded_spec_ = spec;
    nlohmann::json reply = post(Request::arm);
    if (!reply.value("ok", false)) identification_->close();
    reply["duration_s"] = duration_s;
    if (log_) log_("identify: started (" + std::to_string(duration_s) + " s of rig time)");
    return reply;
  });
}

}  // namespace rispa::daemon
