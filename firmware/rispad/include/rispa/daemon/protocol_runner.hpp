#pragma once
// Runs a protocol (protocol.hpp) on the daemon's program mechanism, off the control thread. Its own
// thread builds each phase's program while the phase before it runs and hands it over through the
// mailbox with the loop period it starts at (Program::start_period): the control thread swaps it in at
// exactly that period, bumplessly (the estimator carries over), whatever the builder's timing. In
// virtual time the loop waits for a phase that is due and still being built
// (Program::successor_after_periods). A phase ends at its own program's end (duration_s), so a late hand-over
// (real time) holds, never runs on.
//
// The operator's protocol commands run on the same thread, in order (command()); a stop or disarm ends
// the protocol, and one that arrives while a phase is being built cancels its hand-over (as for programs).

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "rispa/daemon/mailbox.hpp"
#include "rispa/daemon/program.hpp"
#include "rispa/daemon/protocol.hpp"
#include "rispa/daemon/published_status.hpp"

namespace rispa::daemon {

class TelemetrySummary;

enum class ProtocolCommand { start, pause, resume, skip, abort, operator_stopped };

class ProtocolRunner {
 public:
  struct Hooks {
    // Posts a request to the loop and waits for its answer (the caller holds the mailbox lock).
    std::function<nlohmann::json(Request)> request;
    std::function<void(const std::string&)> log;
  };

  ProtocolRunner(const Configuration& configuration, Mailbox& mailbox, const PublishedStatus& status,
                 std::mutex& mailbox_mutex, const std::atomic<uint64_t>& operator_stops, Hooks hooks);
  ~ProtocolRunner();
  ProtocolRunner(const ProtocolRunner&) = delete;
  ProtocolRunner& operator=(const ProtocolRunner&) = delete;
  ProtocolRunner(ProtocolRunner&&) = delete;
  ProtocolRunner& operator=(ProtocolRunner&&) = delete;

  // Names of the phases go to the telemetry summary when a protocol starts (null: none).
  void set_summary(TelemetrySummary* summary) noexcept { summary_ = summary; }
  // Before the loop starts (rispad --protocol, [protocol] file): the protocol starts when its first phase's
  // program, returned here (built from rest), is armed ([program] arm_at_start or `rispactl arm`).
  std::unique_ptr<Program> load(Protocol protocol);

  // An operator's command, run on the runner's thread; the future holds the reply. `stops_seen`: the
  // operator's stops and disarms counted when it was requested.
  std::future<nlohmann::json> command(ProtocolCommand command, std::optional<Protocol> protocol,
                                      uint64_t stops_seen);
  // A protocol is loaded, running or paused (programs, streams and arm are then the protocol's).
  [[nodiscard]] bool active() const;
  // Loaded at start, its first phase waiting for `arm`.
  [[nodiscard]] bool waiting_for_arm() const;
  [[nodiscard]] nlohmann::json status() const;

 private:
  enum class Stage { none, waiting, running, paused, ended };
  struct Slot {
    std::size_t phase = 0;
    int iteration = 0;
    uint32_t id = 0;
    bool started = false;
    int64_t start_period = 0;  // when it started running
    double offset_s = 0.0;     // the program time it started at (a resumed phase)
    std::vector<double> start_mm;
    std::vector<double> end_mm;  // its reference at the phase's end: where the next phase starts
    bool vented = false;
  };
  struct Job {
    ProtocolCommand command;
    std::optional<Protocol> protocol;
    uint64_t stops_seen;
    std::promise<nlohmann::json> reply;
  };

  void run();
  nlohmann::json execute(Job& job);
  nlohmann::json start(Protocol protocol, uint64_t stops_seen);
  [[nodiscard]] nlohmann::json not_running_error() const;
  nlohmann::json pause();
  nlohmann::json resume();
  nlohmann::json skip();
  nlohmann::json abort(const std::string& reason);
  // Follows the loop (which program runs) and builds the next phase ahead.
  void step();
  // Which phase runs now (from the published started program); false when no protocol is active.
  bool follow_loop();
  [[nodiscard]] std::unique_ptr<Program> build(Slot& slot, bool rearm) const;
  // A hold where the reference is now (vented in a rest phase); `in_phase`: a pause, part of the phase.
  [[nodiscard]] std::unique_ptr<Program> hold_here(bool vented, bool in_phase) const;
  // Posts under the mailbox lock unless the operator stopped since the protocol started (then ends it).
  bool post(std::unique_ptr<Program> program);
  void end(const std::string& reason);
  [[nodiscard]] std::optional<Slot> following(const Slot& slot) const;
  [[nodiscard]] int64_t end_period(const Slot& slot) const;
  [[nodiscard]] int64_t period_now() const;
  [[nodiscard]] std::vector<double> here_mm() const;
  [[nodiscard]] nlohmann::json error(const std::string& message) const;

  const Configuration& configuration_;
  Mailbox& mailbox_;
  const PublishedStatus& status_;
  std::mutex& mailbox_mutex_;
  const std::atomic<uint64_t>& operator_stops_;
  Hooks hooks_;
  ProgramBuilder builder_;
  double period_s_;
  TelemetrySummary* summary_ = nullptr;
  mutable std::atomic<uint32_t> next_id_{1};

  // The runner's state: written by its thread under mutex_, read by status() under it.
  mutable std::mutex mutex_;
  Protocol protocol_;
  Stage stage_ = Stage::none;
  std::string end_reason_;
  Slot current_;
  std::optional<Slot> next_;  // posted, waiting for its period
  uint64_t stops_at_start_ = 0;
  int64_t protocol_start_period_ = 0;
  int64_t paused_periods_ = 0;  // of pauses ended
  int64_t pause_started_period_ = 0;
  double paused_t_s_ = 0.0;

  std::mutex queue_mutex_;
  std::condition_variable wake_;
  std::deque<Job> queue_;
  bool quit_ = false;
  std::thread thread_;
};

}  // namespace rispa::daemon
