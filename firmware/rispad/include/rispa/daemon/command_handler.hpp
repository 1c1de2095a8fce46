#pragma once
// The socket's commands, answered on the server thread: never on the control thread. Requests
// that change the loop's state go through the mailbox and wait (bounded) for its answer;
// programs are built here and handed over by pointer.

#include <chrono>
#include <functional>
#include <mutex>
#include <string>

#include <nlohmann/json.hpp>

#include "rispa/daemon/configuration.hpp"
#include "rispa/daemon/mailbox.hpp"
#include "rispa/daemon/program.hpp"
#include "rispa/daemon/published_status.hpp"
#include "rispa/daemon/sim_faults.hpp"
#include "rispa/service/command_server.hpp"

namespace rispa::daemon {

class DaemonCommands final : public service::CommandHandler {
 public:
  // `status_extra` and `stats` add what the daemon owns (RT report, timing, drivers, telemetry).
  DaemonCommands(const Configuration& configuration, Mailbox& mailbox, const PublishedStatus& status,
                 std::function<nlohmann::json()> status_extra, std::function<nlohmann::json()> stats,
                 std::chrono::milliseconds answer_timeout = std::chrono::milliseconds(2000));

  nlohmann::json handle(const std::string& cmd, const nlohmann::json& request) override;

  // The status object (also used by the daemon for its STATUS= line and tests).
  [[nodiscard]] nlohmann::json status() const;

  // Enables "inject" (the simulated rig's fault requests; left null on the board: refused).
  void set_sim_faults(SimFaultRequests* requests) noexcept { sim_faults_ = requests; }

 private:
  nlohmann::json post(Request request);
  nlohmann::json load_program(const nlohmann::json& request);
  nlohmann::json stream(const nlohmann::json& request);
  nlohmann::json stop();
  nlohmann::json arm();
  [[nodiscard]] std::vector<double> published(const std::array<Relaxed<double>, kMaxHcs>& values) const;

  const Configuration& configuration_;
  Mailbox& mailbox_;
  const PublishedStatus& status_;
  std::function<nlohmann::json()> status_extra_;
  std::function<nlohmann::json()> stats_;
  std::chrono::milliseconds answer_timeout_;
  ProgramBuilder builder_;
  std::mutex mutex_;  // one command at a time reaches the mailbox (server thread and main thread)
  ProgramSpec loaded_spec_;  // what `arm` rebuilds a regulation from (it starts where the ring is)
  SimFaultRequests* sim_faults_ = nullptr;
};

}  // namespace rispa::daemon
