#pragma once
// The daemon's control loop in-process against the simulated rig, stepped one period at a time
// on a virtual clock, so tests can inject faults between periods and look at everything.

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "rispa/daemon/configuration.hpp"
#include "rispa/daemon/control_loop.hpp"
#include "rispa/daemon/device_hardware.hpp"
#include "rispa/daemon/hardware_factory.hpp"
#include "rispa/daemon/mailbox.hpp"
#include "rispa/daemon/program.hpp"
#include "rispa/daemon/program_request.hpp"
#include "rispa/daemon/published_status.hpp"
#include "rispa/daemon/sim_transports.hpp"
#include "rispa/service/log_channel.hpp"
#include "rispa/service/periodic_clock.hpp"
#include "rispa/service/timing_stats.hpp"

namespace rispa::testing {

inline daemon::Configuration sim_configuration() {
  return daemon::load_configuration(std::string(RISPA_SOURCE_DIR) + "/config/sim.toml");
}

class SimRig {
 public:
  // Makes the program (armed at start) from the rig's configuration.
  using ProgramMaker = std::function<std::unique_ptr<daemon::Program>(const daemon::Configuration&)>;

  // The program of a JSON text (the socket's and --program's form), built from rest.
  static ProgramMaker from_json(std::string program_json) {
    return [program_json = std::move(program_json)](const daemon::Configuration& configuration) {
      const daemon::ProgramSpec spec = daemon::program_spec_from_json(nlohmann::json::parse(program_json),
                                                                      configuration.hcs_count(), "test");
      return daemon::ProgramBuilder(configuration)
          .build(spec, std::vector<double>(configuration.hcs_count(), 0.0));
    };
  }

  // `program_json`: the program (armed at start); `services` may carry a notifier or telemetry.
  explicit SimRig(const std::string& program_json, daemon::LoopServices extra = {})
      : SimRig(from_json(program_json), extra, true) {}

  // A test's decorator around the rig's hardware, which the loop then drives (the rig keeps the devices).
  using HardwareWrap = std::function<std::unique_ptr<daemon::Hardware>(daemon::Hardware&)>;
  // The devices' transports, for a rig that is not config/sim.toml's simulated one.
  using TransportsMaker = std::function<std::unique_ptr<daemon::Transports>(const daemon::Configuration&)>;

  // `virtual_time` false: the loop behaves as in real time (never waits for the plan's builder), the clock
  // still stepped by the test. `make_transports` (with its `configuration`) replaces the simulated rig's.
  SimRig(const ProgramMaker& make_program, daemon::LoopServices extra, bool virtual_time,
         const HardwareWrap& wrap = {}, daemon::Configuration configuration = sim_configuration(),
         const TransportsMaker& make_transports = {})
      : configuration_(std::move(configuration)),
        hardware_(make_transports ? std::make_unique<daemon::DeviceHardware>(configuration_,
                                                                             make_transports(configuration_))
                                  : daemon::make_hardware(configuration_)),
        wrapped_(wrap ? wrap(*hardware_) : nullptr),
        clock_(configuration_.daemon.loop.period_ns),
        log_([this](service::Severity, const std::string& line) { log_lines_.push_back(line); }),
        timing_(configuration_.daemon.loop.period_ns) {
    auto program = make_program(configuration_);
    initialise_problems_ = hardware_->initialise(std::chrono::nanoseconds{clock_.now_ns()});
    extra.log = &log_;
    extra.timing = &timing_;
    daemon::LoopOptions options;
    options.arm_at_start = true;
    options.virtual_time = virtual_time;
    daemon::Hardware& driven = wrapped_ ? *wrapped_ : *hardware_;
    loop_ = std::make_unique<daemon::ControlLoop>(configuration_, driven, mailbox_, status_, extra, options,
                                                  std::move(program));
    clock_.restart();
    loop_->begin(clock_.now_ns());
  }

  // The test thread in the control thread's place: one cycle a period, on the virtual clock.
  void step(int periods = 1) {
    for (int i = 0; i < periods; ++i) loop_->cycle(clock_.wait_next());
  }
  // Steps until `state` (at most max_periods); returns the periods it took, -1 if never.
  int step_until(daemon::State state, int max_periods) {
    for (int i = 1; i <= max_periods; ++i) {
      step();
      if (loop_->state() == state) return i;
    }
    return -1;
  }
  // Formats the queued log lines (the test thread is the log consumer).
  const std::vector<std::string>& log_lines() {
    log_.process(service::monotonic_now_ns());
    return log_lines_;
  }

  [[nodiscard]] const daemon::Configuration& configuration() const noexcept { return configuration_; }
  [[nodiscard]] daemon::ControlLoop& loop() noexcept { return *loop_; }
  [[nodiscard]] daemon::Mailbox& mailbox() noexcept { return mailbox_; }
  [[nodiscard]] daemon::PublishedStatus& status() noexcept { return status_; }
  [[nodiscard]] daemon::DeviceHardware& hardware() noexcept { return *hardware_; }
  // What the devices' initialise() reported before the loop began (empty: all well).
  [[nodiscard]] const std::vector<std::string>& initialise_problems() const noexcept {
    return initialise_problems_;
  }
  // The simulated rig's transports (std::bad_cast on a rig with other transports).
  [[nodiscard]] daemon::SimTransports& sim() {
    return dynamic_cast<daemon::SimTransports&>(hardware_->transports());
  }
  [[nodiscard]] service::VirtualClock& clock() noexcept { return clock_; }
  // What the valve node and the enable line hold: "enable=1 setpoints=28000,...".
  [[nodiscard]] std::string devices_line() {
    auto& board = sim().board();
    std::string line = "enable=" + std::to_string(board.valve_enable().value() ? 1 : 0) + " setpoints=";
    for (std::size_t i = 0; i < configuration_.hcs_count(); ++i) {
      line += std::to_string(board.node().setpoint_raw(i)) + (i + 1 < configuration_.hcs_count() ? "," : "");
    }
    return line;
  }
  [[nodiscard]] service::TimingStats& timing() noexcept { return timing_; }

 private:
  daemon::Configuration configuration_;
  std::unique_ptr<daemon::DeviceHardware> hardware_;
  std::unique_ptr<daemon::Hardware> wrapped_;
  std::vector<std::string> initialise_problems_;
  service::VirtualClock clock_;
  std::vector<std::string> log_lines_;
  service::LogChannel log_;
  service::TimingStats timing_;
  daemon::Mailbox mailbox_;
  daemon::PublishedStatus status_;
  std::unique_ptr<daemon::ControlLoop> loop_;
};

}  // namespace rispa::testing
