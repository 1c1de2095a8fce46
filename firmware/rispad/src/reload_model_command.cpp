// The socket command "reload-model" (rispactl reload-model): the configuration is read again, with its
// includes (identified_model.toml after `rispactl identify`), and its [model] replaces the model new plans
// are built from; a loaded program is rebuilt on it, so the next arm runs on the new model (from the measured
// state, like every arm: no jump). Only while nothing is actuated (idle or safe, no protocol): a running
// plan is never swapped under the controller. The file is read and the plan built on the server's worker
// thread; a file with a problem is refused with that problem (file, line, key) and the old model kept.
// The rest of the configuration is not reloaded (restart rispad for that); --set overrides are not reapplied.

#include "rispa/daemon/command_handler.hpp"

namespace rispa::daemon {
namespace {

using service::error_reply;

// Why `fresh` cannot replace the model in use without a restart, if it cannot.
std::optional<std::string> incompatible(const model::RingParameters& in_use,
                                        const model::RingParameters& fresh) {
  if (fresh.hcs.size() != in_use.hcs.size()) {
    return "it has " + std::to_string(fresh.hcs.size()) + " HCS, rispad runs " +
           std::to_string(in_use.hcs.size()) + ": restart rispad to change the ring";
  }
  for (std::size_t i = 0; i < fresh.hcs.size(); ++i) {
    if (fresh.hcs[i].stroke_m != in_use.hcs[i].stroke_m)
      return "HCS " + std::to_string(i + 1) + "'s stroke_m changed: restart rispad to change the stroke";
  }
  return std::nullopt;
}

}  // namespace

service::CommandResult DaemonCommands::reload_model(const nlohmann::json& request) {
  for (const auto& [key, value] : request.items())
    if (key != "cmd") return error_reply("reload-model takes no keys");
  const auto refused = [this](const std::string& why) {
    nlohmann::json reply = error_reply("reload-model: " + why + "; the model in use is kept");
    reply["state"] = to_string(status_.state.get());
    return reply;
  };
  const auto not_disarmed = [this]() -> std::optional<std::string> {
    if (is_actuating(status_.state.get()))
      return std::string("refused while rispad is ") + to_string(status_.state.get()) + " (disarm first)";
    if (protocols_->active()) return std::string("refused while a protocol runs");
    return std::nullopt;
  };
  if (auto problem = not_disarmed()) return refused(*problem);
  return later([this, refused, not_disarmed](uint64_t stops_seen) -> nlohmann::json {
    Configuration fresh;
    try {
      fresh = load_configuration(configuration_.path);
    } catch (const std::exception& problem) {  // config::ConfigError: file, line and key
      return refused(problem.what());
    }
    if (auto problem = incompatible(*configuration_.model_in_use->get(), fresh.model))
      return refused(*problem);
    ModelInUse::Previous previous = configuration_.model_in_use->replace(fresh.model, configuration_.path);
    // The loaded program's plan is rebuilt on the new model (an arm rebuilds a regulation anyway).
    std::unique_ptr<Program> rebuilt;
    try {
      if (loaded_spec_.kind != ProgramKind::none && loaded_spec_.kind != ProgramKind::stream &&
          loaded_spec_.kind != ProgramKind::identify && status_.program_loaded.get())
        rebuilt = builder_.build(loaded_spec_, published(status_.position_mm));
    } catch (const std::exception& problem) {
      configuration_.model_in_use->restore(std::move(previous));
      return refused(std::string("the loaded program does not build on it: ") + problem.what());
    }
    const std::lock_guard lock(mutex_);
    if (auto problem = not_disarmed()) {
      configuration_.model_in_use->restore(std::move(previous));
      return refused(*problem);
    }
    if (overtaken(stops_seen)) {
      configuration_.model_in_use->restore(std::move(previous));
      return overtaken_reply();
    }
    if (rebuilt) mailbox_.post_program(std::move(rebuilt));
    const auto [in_use, reloads] = configuration_.model_in_use->source();
    if (log_)
      log_("model: reloaded from " + in_use + " (with its includes; reload " + std::to_string(reloads) + ")");
    nlohmann::json stiffness = nlohmann::json::array();
    for (const auto& hcs : fresh.model.hcs) stiffness.push_back(hcs.stiffness_n_per_m);
    return {{"ok", true},
            {"state", to_string(status_.state.get())},
            {"model", {{"file", in_use}, {"reloads", reloads}}},
            {"program_rebuilt", rebuilt != nullptr},
            {"stiffness_n_per_m", stiffness}};
  });
}

}  // namespace rispa::daemon
