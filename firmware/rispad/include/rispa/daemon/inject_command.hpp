#pragma once
// The socket command "inject" (rispactl inject FAULT [hcs=N]): run-time fault injection into the
// simulated rig, refused on the board.
//   {"cmd":"inject","fault":"sensor_stuck","hcs":2} ->
//   {"ok":true,"fault":"sensor_stuck","hcs":2,"trips":"sensor_stale"}
//   {"cmd":"inject","fault":"list"}                  ->
//   {"ok":true,"faults":[{"name":..,"per_hcs":..,"trips":..},..]}

#include <chrono>
#include <nlohmann/json.hpp>

#include "rispa/daemon/configuration.hpp"
#include "rispa/daemon/published_status.hpp"
#include "rispa/daemon/sim_faults.hpp"

namespace rispa::daemon {

// `requests` is null on the board backend (refused). Waits at most `answer_timeout` for the control
// thread to take the request. The caller serialises calls.
nlohmann::json inject_command(const nlohmann::json& request, SimFaultRequests* requests,
                              const Configuration& configuration, const PublishedStatus& status,
                              std::chrono::milliseconds answer_timeout);

}  // namespace rispa::daemon
