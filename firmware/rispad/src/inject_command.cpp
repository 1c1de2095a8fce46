#include "rispa/daemon/inject_command.hpp"

#include <optional>
#include <string>
#include <thread>

#include "rispa/service/command_server.hpp"

namespace rispa::daemon {
namespace {

constexpr double kMaxAtS = 1e6;  // within the request word's millisecond schedule (49 days)

std::string valid_names() {
  std::string names;
  for (const SimFaultInfo& info : sim_faults()) names += (names.empty() ? "" : ", ") + std::string(info.name);
  return names;
}

nlohmann::json fault_list() {
  nlohmann::json list = nlohmann::json::array();
  for (const SimFaultInfo& info : sim_faults()) {
    list.push_back({{"name", info.name}, {"per_hcs", info.per_hcs}, {"trips", info.trips}});
  }
  return {{"ok", true}, {"faults", list}};
}

}  // namespace

nlohmann::json inject_command(const nlohmann::json& request, SimFaultRequests* requests,
                              const Configuration& configuration, const PublishedStatus& status,
                              std::chrono::milliseconds answer_timeout) {
  if (requests == nullptr) {
    return service::error_reply(
        std::string("inject works only with the simulated rig ([hardware] backend = \"sim\"); "
                    "this rispad drives the board (backend ") +
        to_string(configuration.daemon.backend) + ")");
  }
  for (const auto& [key, value] : request.items()) {
    if (key != "cmd" && key != "fault" && key != "hcs" && key != "at_s")
      return service::error_reply("inject: unknown key (keys: fault, hcs, at_s)");
  }
  const auto fault_field = request.find("fault");
  if (fault_field == request.end() || !fault_field->is_string()) {
    return service::error_reply("inject needs fault: one of list, " + valid_names());
  }
  const std::string name = fault_field->get<std::string>();
  if (name == "list") return fault_list();
  const SimFaultInfo* info = find_sim_fault(name);
  if (info == nullptr)
    return service::error_reply("inject: unknown fault name; valid: list, " + valid_names());

  const std::size_t hcs_count = configuration.hcs_count();
  int64_t hcs = 1;
  if (const auto field = request.find("hcs"); field != request.end()) {
    if (!info->per_hcs) return service::error_reply("inject " + name + " takes no hcs (it is not per HCS)");
    if (!field->is_number_integer() || field->get<int64_t>() < 1 ||
        field->get<int64_t>() > static_cast<int64_t>(hcs_count)) {
      return service::error_reply("inject: hcs is an integer in [1, " + std::to_string(hcs_count) + "]");
    }
    hcs = field->get<int64_t>();
  }
  const auto index = static_cast<std::size_t>(hcs - 1);
  if (info->fault == SimFault::mux_error && !configuration.daemon.sensors.at(index).mux) {
    return service::error_reply("inject mux_error: the sensor of hcs " + std::to_string(hcs) + " has no mux");
  }

  std::optional<double> at_s;
  if (const auto field = request.find("at_s"); field != request.end()) {
    if (!field->is_number() || !(field->get<double>() >= 0.0 && field->get<double>() <= kMaxAtS)) {
      return service::error_reply("inject: at_s is a program time in seconds, in [0, " +
                                  std::to_string(static_cast<int>(kMaxAtS)) + "]");
    }
    at_s = field->get<double>();
  }

  const uint64_t sequence = requests->post(info->fault, index, at_s);
  nlohmann::json reply = {{"ok", true}, {"fault", name}, {"trips", info->trips}};
  if (info->per_hcs) reply["hcs"] = hcs;
  if (at_s) {
    // Scheduled: taken when a running program's clock reaches at_s, long after this reply.
    reply["at_s"] = *at_s;
    return reply;
  }
  const auto deadline = std::chrono::steady_clock::now() + answer_timeout;
  while (!requests->applied(sequence)) {
    if (status.finished.get() || std::chrono::steady_clock::now() > deadline) {
      return service::error_reply("inject: the control loop did not take the fault");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return reply;
}

}  // namespace rispa::daemon
