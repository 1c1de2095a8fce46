#pragma once
// The socket's commands, answered on the server thread: never on the control thread. Requests
// that change the loop's state go through the mailbox and wait (bounded) for its answer.
// program, stream and arm build a program (a trajectory file, the FH-SDRE plan: up to about a
// second) on the server's worker thread and hand it over by pointer; status, stop, disarm and
// reset are answered meanwhile. A stop or disarm cancels every build requested before it that has
// not been handed over yet (its reply: "cancelled: ..."): the operator's stop is never undone by a
// program that happened to finish building after it.

#include <atomic>
#include <chrono>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>

#include "rispa/daemon/calibrate_command.hpp"
#include "rispa/daemon/configuration.hpp"
#include "rispa/daemon/identification_sampling.hpp"
#include "rispa/daemon/mailbox.hpp"
#include "rispa/daemon/marker_book.hpp"
#include "rispa/daemon/program.hpp"
#include "rispa/daemon/protocol_runner.hpp"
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

  service::CommandResult handle(const std::string& cmd, const nlohmann::json& request) override;

  // The status object (also used by the daemon for its STATUS= line and tests).
  [[nodiscard]] nlohmann::json status() const;

  // Enables "inject" (the simulated rig's fault requests; left null on the board: refused).
  void set_sim_faults(SimFaultRequests* requests) noexcept { sim_faults_ = requests; }
  // Enables "calibrate" (the counts the loop copies; the simulated rig's gauge blocks, null on the board).
  void set_calibration_sampling(CountSampler* sampler, SimHoldRequests* holds) noexcept {
    calibration_ = {sampler, holds};
  }
  // Enables "identify" (the record the loop copies while an identify program runs).
  void set_identification_sampling(IdentificationSampler* sampler) noexcept { identification_ = sampler; }
  // Where `mark` texts go (null: no telemetry file, the mark is only logged) and log lines.
  void set_markers(MarkerBook* markers) noexcept { markers_ = markers; }
  void set_log(std::function<void(const std::string&)> log) { log_ = std::move(log); }
  ProtocolRunner& protocols() noexcept { return *protocols_; }

 private:
  nlohmann::json post(Request request);
  service::CommandResult load_program(const nlohmann::json& request);
  service::CommandResult stream(const nlohmann::json& request);
  nlohmann::json stop();
  service::CommandResult arm();
  service::CommandResult protocol(const nlohmann::json& request);
  nlohmann::json mark(const nlohmann::json& request);
  // identify_command.cpp, reload_model_command.cpp.
  service::CommandResult identify(const nlohmann::json& request);
  service::CommandResult reload_model(const nlohmann::json& request);
  // Empty when `what` (a commissioning step) may run: idle, no fault latched, no protocol.
  [[nodiscard]] std::optional<std::string> not_idle_and_healthy(const std::string& what) const;
  // Refused while a protocol runs: it owns the program slot (abort it first).
  [[nodiscard]] std::optional<nlohmann::json> protocol_owns_programs() const;
  // Work for the worker thread; it receives the count of stops/disarms seen when it was requested.
  service::CommandResult later(std::function<nlohmann::json(uint64_t stops_seen)> work);
  nlohmann::json stopped_by_operator(nlohmann::json reply);
  [[nodiscard]] bool overtaken(uint64_t stops_seen) const;
  [[nodiscard]] nlohmann::json overtaken_reply() const;
  [[nodiscard]] std::vector<double> published(const std::array<Published<double>, kMaxHcs>& values) const;

  const Configuration& configuration_;
  Mailbox& mailbox_;
  const PublishedStatus& status_;
  std::function<nlohmann::json()> status_extra_;
  std::function<nlohmann::json()> stats_;
  std::chrono::milliseconds answer_timeout_;
  ProgramBuilder builder_;
  std::mutex mutex_;         // one command at a time reaches the mailbox (server, worker and main thread)
  ProgramSpec loaded_spec_;  // what `arm` rebuilds a regulation from (only the worker thread uses it)
  std::atomic<uint64_t> operator_stops_{0};  // stops and disarms so far
  SimFaultRequests* sim_faults_ = nullptr;
  CalibrationSampling calibration_;
  IdentificationSampler* identification_ = nullptr;
  MarkerBook* markers_ = nullptr;
  std::function<void(const std::string&)> log_;
  std::unique_ptr<ProtocolRunner> protocols_;  // last: its thread uses the members above
};

}  // namespace rispa::daemon
