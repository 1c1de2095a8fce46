#pragma once
// One loop for the board and the simulated plant. Each period (cycle()):
//   read sensors and valve feedback → requests and program handover → device faults →
//   estimate + FH-SDRE gains (Controller) → envelope guard → rate limit and saturation →
//   write set-points and valve_enable → telemetry record → watchdog kick when healthy →
//   advance (the simulated plant and mocks step over the period; nothing on the board).
// After construction cycle() is noexcept and allocation-free: it never locks, logs to a file or
// frees (programs go back through the mailbox, log lines through the lock-free log channel).

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>

#include "rispa/control/controller.hpp"
#include "rispa/daemon/calibration_sampling.hpp"
#include "rispa/daemon/configuration.hpp"
#include "rispa/daemon/envelope_guard.hpp"
#include "rispa/daemon/fault.hpp"
#include "rispa/daemon/hardware.hpp"
#include "rispa/daemon/identification_sampling.hpp"
#include "rispa/daemon/mailbox.hpp"
#include "rispa/daemon/output_shaper.hpp"
#include "rispa/daemon/published_status.hpp"
#include "rispa/daemon/record_broadcast.hpp"
#include "rispa/daemon/saturation_monitor.hpp"
#include "rispa/daemon/state_machine.hpp"
#include "rispa/daemon/telemetry_record.hpp"
#include "rispa/model/reference.hpp"
#include "rispa/service/log_channel.hpp"
#include "rispa/service/notifier.hpp"
#include "rispa/service/periodic_clock.hpp"
#include "rispa/service/timing_stats.hpp"

namespace rispa::daemon {

// Optional collaborators (null: not used).
struct LoopServices {
  service::LogChannel* log = nullptr;
  TelemetryWriter* telemetry = nullptr;
  service::Notifier* notifier = nullptr;
  service::TimingStats* timing = nullptr;
  const std::atomic<bool>* shutdown = nullptr;              // set by the signal handler
  const std::atomic<bool>* exception = nullptr;             // set when another thread caught an exception
  RecordBroadcast* broadcast = nullptr;                     // every record, for subscriptions (wait-free)
  CountSampler* count_sampler = nullptr;                    // raw counts for a sensor calibration
  IdentificationSampler* identification_sampler = nullptr;  // an identify program's commands and positions
};

struct LoopOptions {
  double duration_s = 0.0;    // 0: until shut down
  bool rt_ok = true;          // outcome of the real-time set-up
  bool arm_at_start = false;  // arm the loaded program once self-test passes
  bool virtual_time = false;  // telemetry back-pressure instead of drops (see README)
};

class ControlLoop {
 public:
  ControlLoop(const Configuration& configuration, Hardware& hardware, Mailbox& mailbox,
              PublishedStatus& status, LoopServices services, LoopOptions options,
              std::unique_ptr<Program> loaded);
  ~ControlLoop();
  ControlLoop(const ControlLoop&) = delete;
  ControlLoop& operator=(const ControlLoop&) = delete;
  ControlLoop(ControlLoop&&) = delete;
  ControlLoop& operator=(ControlLoop&&) = delete;

  // Boot → self-test; the schedule starts at start_ns (the clock's time).
  void begin(int64_t start_ns) noexcept;
  // The outcome of the real-time set-up, known on the control thread just before begin().
  void set_rt_ok(bool ok) noexcept { options_.rt_ok = ok; }
  void cycle(const service::TickInfo& tick) noexcept;
  // Vent and drop valve_enable, NMT stop (shutdown path, after the last cycle).
  void finish(int64_t now_ns) noexcept;

  [[nodiscard]] bool finished() const noexcept { return finished_; }
  [[nodiscard]] State state() const noexcept { return state_; }
  [[nodiscard]] FaultMask faults() const noexcept { return faults_; }
  [[nodiscard]] const Measurement& measurement() const noexcept { return measurement_; }
  [[nodiscard]] const TelemetryRecord& last_record() const noexcept { return record_; }
  // The failing fault that is not a requested shutdown (exit code 1).
  [[nodiscard]] bool ended_in_fault() const noexcept { return (faults_ & ~bit(Fault::signal)) != 0; }

 private:
  void apply(Event event) noexcept;
  void trip(Fault fault, uint32_t channel, double value) noexcept;
  void handle_request() noexcept;
  void take_program() noexcept;
  void switch_program(Program* program) noexcept;
  bool arm() noexcept;
  // The estimator (re)started at the measured state on the program's plan.
  bool start_estimator() noexcept;
  // The program starts running now (at its start_t_s): program time, the published start word.
  void start_program_clock() noexcept;
  // Actuating: running or holding, and the program is not a vented rest phase.
  [[nodiscard]] bool actuating() const noexcept {
    return is_actuating(state_) && !(program_ != nullptr && program_->vented);
  }
  // Virtual time only: a protocol's next phase due now and still being built is waited for.
  void wait_for_due_program() noexcept;
  [[nodiscard]] FaultMask device_faults(uint32_t& channel) const noexcept;
  void self_test_step(FaultMask detected) noexcept;
  void run_controller(double period_s) noexcept;
  // Time at the pressure limit: the warning log line and the pressure_saturated fault.
  void watch_saturation(bool actuating) noexcept;
  // A running identify program: this period's command (as written) and measured position of the excited HCS.
  void record_identification(bool actuating) noexcept;
  void sample_reference(double t_s) noexcept;
  void wait_for_plan(const control::ProgramPlan& plan, double t_s) noexcept;
  void publish() noexcept;
  // The clock exec_us is measured on: the wall clock in real time, the thread's CPU clock in virtual time.
  [[nodiscard]] int64_t exec_clock_ns() const noexcept;
  void push_telemetry(const service::TickInfo& tick, int64_t exec_ns) noexcept;
  [[nodiscard]] bool shutdown_requested() const noexcept;
  void reset_latches() noexcept;

  const Configuration& configuration_;
  Hardware& hardware_;
  Mailbox& mailbox_;
  PublishedStatus& status_;
  LoopServices services_;
  LoopOptions options_;
  std::size_t hcs_count_;
  int64_t period_ns_;
  control::Controller controller_;
  EnvelopeGuard guard_;
  OutputShaper shaper_;
  SaturationMonitor saturation_;

  State state_ = State::boot;
  FaultMask faults_ = 0;
  bool finished_ = false;
  bool write_failed_ = false;
  int64_t start_ns_ = 0;
  int64_t now_ns_ = 0;
  double time_s_ = 0.0;
  double self_test_started_s_ = 0.0;

  Program* program_ = nullptr;    // loaded / running; owned, freed via the mailbox
  bool holding_own_plan_ = true;  // in hold: the program's own plan (false: its hold_plan)
  int64_t program_start_ns_ = 0;
  int64_t hold_start_ns_ = 0;
  double program_t_s_ = 0.0;
  int64_t period_index_ = 0;    // loop periods since start (the schedule of protocol phases)
  uint16_t phase_ = 0;          // the protocol phase running, 0 once its program ended
  int64_t successor_due_ = -1;  // the period the running program's successor is due at (-1: none)

  Measurement measurement_;
  std::array<double, kMaxHcs>
      law_command_kpa_{};                      // the controller's output, before rate limit and saturation
  std::array<double, kMaxHcs> command_kpa_{};  // what goes to the valve node
  std::array<double, kMaxHcs> applied_kpa_{};  // what went to it last period (the estimator's input)
  std::array<double, kMaxHcs> truth_mm_{};
  std::array<model::ReferenceSample, kMaxHcs> reference_{};  // the program's (requested) reference
  std::array<double, kMaxHcs> tracked_mm_{};  // the plan's reference, what the controller tracks
  TelemetryRecord record_;
  uint64_t ticks_ = 0;
  uint64_t telemetry_pushed_ = 0;
  int64_t virtual_wait_ns_ =
      0;  // this cycle's waits for the plan builder (virtual time only), not in exec_us
};

}  // namespace rispa::daemon
