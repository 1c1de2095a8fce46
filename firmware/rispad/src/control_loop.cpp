#include "rispa/daemon/control_loop.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <span>

#include "rispa/daemon/log_messages.hpp"

namespace rispa::daemon {
namespace {

// Virtual time only: waits (polling) while `waiting()` holds; returns the thread CPU time the polling took.
// Such waits are the simulation's, not the cycle's work, and are kept out of exec_us: a virtual-time run that
// outpaces the plan builder would otherwise count overruns a real-time run cannot have (there it faults
// plan_behind).
template <typename Waiting>
int64_t wait_while(Waiting waiting) noexcept {
  if (!waiting()) return 0;
  const int64_t start_ns = service::thread_cpu_now_ns();
  while (waiting()) {
    timespec pause{0, 200'000};
    ::nanosleep(&pause, nullptr);
  }
  return service::thread_cpu_now_ns() - start_ns;
}

using drivers::ChannelStatus;
using drivers::LinkStatus;
using drivers::SensorStatus;

EnvelopeLimits envelope_limits(const LimitsConfig& limits) {
  return EnvelopeLimits{limits.p_trip_kpa, limits.stroke_min_mm, limits.stroke_max_mm,
                        limits.persistence_periods};
}

// Where the commands saturate: p_max, or the controller's own limit when that is lower.
std::vector<double> saturation_kpa(const Configuration& configuration) {
  std::vector<double> limit_kpa = configuration.daemon.limits.p_max_kpa;
  for (double& p : limit_kpa) p = std::min(p, configuration.controller.pressure_max_pa * 1e-3);
  return limit_kpa;
}

// A healthy sensor reads ok; recovering means it failed a moment ago and is not trusted yet.
FaultMask sensor_fault(SensorStatus status) noexcept {
  switch (status) {
    case SensorStatus::ok:
      return 0;
    case SensorStatus::recovering:
    case SensorStatus::not_initialised:
    case SensorStatus::nack:
    case SensorStatus::disconnected:
    case SensorStatus::mux_error:
      return bit(Fault::sensor_bus);
    case SensorStatus::wrong_id:
    case SensorStatus::config_mismatch:
      return bit(Fault::sensor_identity);
    case SensorStatus::stuck:
      return bit(Fault::sensor_stale);
    case SensorStatus::saturated:
      return bit(Fault::sensor_saturated);
  }
  return bit(Fault::hardware);
}

FaultMask link_fault(LinkStatus status) noexcept {
  switch (status) {
    case LinkStatus::ok:
      return 0;
    case LinkStatus::heartbeat_lost:
    case LinkStatus::not_operational:
      return bit(Fault::heartbeat_lost);
    case LinkStatus::emergency:
      return bit(Fault::valve_node_emcy);
    case LinkStatus::bus_off:
    case LinkStatus::error_passive:
      return bit(Fault::can_bus_off);
    case LinkStatus::missed_actuation:
      return bit(Fault::actuation_missed);
    case LinkStatus::recovering:
    case LinkStatus::not_started:
    case LinkStatus::io_error:
      return bit(Fault::hardware);
  }
  return bit(Fault::hardware);
}

FaultMask channel_fault(ChannelStatus status) noexcept {
  switch (status) {
    case ChannelStatus::ok:
      return 0;
    case ChannelStatus::no_feedback:
      return bit(Fault::pressure_feedback);
    case ChannelStatus::stuck_open:
      return bit(Fault::valve_stuck_open);
  }
  return bit(Fault::hardware);
}

Fault lowest(FaultMask mask) noexcept {
  for (uint32_t i = 0; i < 32; ++i) {
    if (((mask >> i) & 1U) != 0) return static_cast<Fault>(FaultMask{1} << i);
  }
  return Fault::hardware;
}

}  // namespace

ControlLoop::ControlLoop(const Configuration& configuration, Hardware& hardware, Mailbox& mailbox,
                         PublishedStatus& status, LoopServices services, LoopOptions options,
                         std::unique_ptr<Program> loaded)
    : configuration_(configuration),
      hardware_(hardware),
      mailbox_(mailbox),
      status_(status),
      services_(services),
      options_(options),
      hcs_count_(configuration.hcs_count()),
      period_ns_(configuration.daemon.loop.period_ns),
      controller_(configuration.hcs_count()),
      guard_(envelope_limits(configuration.daemon.limits), configuration.hcs_count()),
      shaper_(configuration.daemon.limits.p_max_kpa, configuration.daemon.limits.rate_limit_kpa_per_s),
      saturation_(
          saturation_kpa(configuration),
          {configuration.daemon.limits.saturation_warn_s, configuration.daemon.limits.saturation_fault_s},
          static_cast<double>(configuration.daemon.loop.period_ns) * 1e-9),
      program_(loaded.release()) {
  messages::prepare();
  measurement_.hcs_count = hcs_count_;
  status_.program_loaded.set(program_ != nullptr);
  status_.program_kind.set(program_ != nullptr ? program_->spec.kind : ProgramKind::none);
}

ControlLoop::~ControlLoop() { delete program_; }

void ControlLoop::apply(Event event) noexcept {
  const bool holds = program_ != nullptr && program_->holds_at_end();
  const Transition transition = next_state(state_, event, holds);
  if (!transition.accepted || transition.next == state_) return;
  state_ = transition.next;
  if (!is_actuating(state_)) controller_.disarm();
  status_.state.set(state_);
  if (services_.log != nullptr) services_.log->post(messages::entered(state_), {time_s_});
}

void ControlLoop::trip(Fault fault, uint32_t channel, double value) noexcept {
  const FaultMask b = bit(fault);
  if ((faults_ & b) != 0 && state_ == State::safe) return;
  if (faults_ == 0) {
    status_.first_fault.set(b);
    status_.fault_channel.set(channel);
    status_.fault_value.set(value);
    status_.fault_time_s.set(time_s_);
  }
  faults_ |= b;
  status_.faults.set(faults_);
  if (services_.log != nullptr)
    services_.log->post(messages::fault(fault), {static_cast<double>(channel), value, time_s_});
  apply(Event::fault);
}

void ControlLoop::begin(int64_t start_ns) noexcept {
  start_ns_ = start_ns;
  now_ns_ = start_ns;
  self_test_started_s_ = 0.0;
  apply(Event::self_test_started);
  if (!options_.rt_ok && configuration_.daemon.rt.on_failure == RtFailurePolicy::refuse) {
    // The board never arms without real time: fail self-test and latch the reason.
    trip(Fault::rt_setup, 0, 0.0);
  }
}

FaultMask ControlLoop::device_faults(uint32_t& channel) const noexcept {
  FaultMask mask = 0;
  channel = 0;
  for (std::size_t i = 0; i < hcs_count_; ++i) {
    const FaultMask f = sensor_fault(measurement_.sensor[i]) | channel_fault(measurement_.channel[i]);
    if (f != 0 && channel == 0) channel = static_cast<uint32_t>(i + 1);
    mask |= f;
  }
  mask |= link_fault(measurement_.link);
  if (measurement_.estop.trip()) mask |= bit(Fault::estop);
  if (write_failed_) mask |= bit(Fault::actuation_missed);
  return mask;
}

void ControlLoop::self_test_step(FaultMask detected) noexcept {
  status_.unhealthy.set(detected);
  if (detected == 0) {
    apply(Event::self_test_passed);
    if (options_.arm_at_start) (void)arm();
    return;
  }
  if (time_s_ - self_test_started_s_ > configuration_.daemon.limits.self_test_timeout_s) {
    if (services_.log != nullptr)
      services_.log->post(messages::kSelfTestWaiting, {static_cast<double>(detected)});
    faults_ |= detected;
    trip(Fault::self_test, 0, static_cast<double>(detected));
  }
}

bool ControlLoop::start_estimator() noexcept {
  const control::ControlStatus armed =
      controller_.arm(*program_->plan, std::span<const double>(measurement_.position_mm.data(), hcs_count_),
                      std::span<const double>(measurement_.pressure_kpa.data(), hcs_count_));
  if (armed != control::ControlStatus::ok) {
    if (services_.log != nullptr) services_.log->post(messages::kArmRefused, {static_cast<double>(armed)});
    return false;
  }
  return true;
}

void ControlLoop::start_program_clock() noexcept {
  program_start_ns_ = now_ns_ - static_cast<int64_t>(std::llround(program_->start_t_s * 1e9));
  program_t_s_ = program_->start_t_s;
  holding_own_plan_ = true;
  phase_ = program_->phase;
  successor_due_ =
      program_->successor_after_periods >= 0 ? period_index_ + program_->successor_after_periods : -1;
  status_.started_program.set(started_program_word(program_->id, period_index_));
}

bool ControlLoop::arm() noexcept {
  if (program_ == nullptr) return false;
  if (!program_->vented && !start_estimator()) return false;
  start_program_clock();
  apply(Event::arm);
  return state_ == State::running;
}

void ControlLoop::reset_latches() noexcept {
  faults_ = 0;
  guard_.reset();
  status_.faults.set(0);
  status_.first_fault.set(0);
  status_.fault_channel.set(0);
  status_.fault_value.set(0.0);
}

void ControlLoop::handle_request() noexcept {
  uint64_t sequence = 0;
  const Request request = mailbox_.take_request(sequence);
  if (request == Request::none) return;
  Refusal refusal = Refusal::none;
  switch (request) {
    case Request::arm:
      // Two causes of wrong_state, checked in their order: not idle or hold, and arm() refusing.
      if (state_ != State::idle && state_ != State::hold) {  // NOLINT(bugprone-branch-clone)
        refusal = Refusal::wrong_state;
      } else if (program_ == nullptr) {
        refusal = Refusal::no_program;
      } else if (!arm()) {
        refusal = Refusal::wrong_state;
      }
      break;
    case Request::disarm:
      if (state_ == State::running || state_ == State::hold) {
        apply(Event::disarm);
      } else {
        refusal = Refusal::wrong_state;
      }
      break;
    case Request::reset: {
      uint32_t channel = 0;
      const bool rt_blocks =
          !options_.rt_ok && configuration_.daemon.rt.on_failure == RtFailurePolicy::refuse;
      if (state_ != State::safe) {
        refusal = Refusal::wrong_state;
      } else if (device_faults(channel) != 0 || rt_blocks) {
        refusal = Refusal::faults_active;
      } else {
        reset_latches();
        apply(Event::reset);
      }
      break;
    }
    case Request::shutdown:
      finished_ = true;
      break;
    case Request::none:
      break;
  }
  mailbox_.answer(sequence, refusal);
}

void ControlLoop::switch_program(Program* program) noexcept {
  Program* old = program_;
  const bool was_vented = old != nullptr && old->vented;
  program_ = program;
  (void)mailbox_.retire(old);  // take_program() checked that a slot is free
  status_.program_loaded.set(true);
  status_.program_kind.set(program->spec.kind);
  if (services_.log != nullptr) {
    services_.log->post(messages::kProgramSwitched, {static_cast<double>(program->spec.kind), time_s_});
  }
  if (!is_actuating(state_)) return;
  // Running or holding: the new program takes over at once; the estimator carries over (bumpless),
  // unless it was vented (a rest phase) or the program asks to start from rest.
  if (program->vented) {
    controller_.disarm();
  } else if ((was_vented || program->rearm) && !start_estimator()) {
    trip(Fault::estimator, 0, 0.0);
    return;
  }
  start_program_clock();
  if (program->enter_hold) {
    if (state_ == State::running) apply(Event::program_ended);
  } else if (state_ == State::hold) {
    apply(Event::arm);
  }
}

void ControlLoop::wait_for_due_program() noexcept {
  virtual_wait_ns_ += wait_while([this] {
    return is_actuating(state_) && successor_due_ >= 0 && successor_due_ <= period_index_ &&
           mailbox_.successor_missing() && !shutdown_requested();
  });
}

void ControlLoop::take_program() noexcept {
  if (options_.virtual_time) wait_for_due_program();
  if (Program* program = mailbox_.take_program(period_index_)) switch_program(program);
}

void ControlLoop::sample_reference(double t_s) noexcept {
  if (program_ == nullptr) {
    std::fill(reference_.begin(), reference_.end(), model::ReferenceSample{});
    return;
  }
  const bool own = holding_own_plan_ || !program_->hold_reference;
  if (own && !program_->reference) {
    // A streamed trajectory: the reference as the plan sampled it (the last one shown while not in the ring).
    const control::ProgramPlan& plan = *program_->plan;
    const std::int64_t sample = plan.sample_at(t_s);
    for (std::size_t i = 0; i < hcs_count_; ++i) {
      const double z_mm = plan.sampled_reference_mm(i, sample);
      if (std::isfinite(z_mm)) reference_[i] = {z_mm * 1e-3, 0.0, 0.0};
    }
    return;
  }
  const model::Reference& reference = own ? *program_->reference : *program_->hold_reference;
  reference.sample(t_s, std::span<model::ReferenceSample>(reference_.data(), hcs_count_));
}

void ControlLoop::wait_for_plan(const control::ProgramPlan& plan, double t_s) noexcept {
  // Virtual time has no deadline: wait for the builder, as for the telemetry writer (deterministic runs).
  const std::int64_t sample = plan.sample_at(t_s);
  virtual_wait_ns_ +=
      wait_while([&] { return !plan.ready(sample) && !plan.input_failed() && !shutdown_requested(); });
}

void ControlLoop::run_controller(double period_s) noexcept {
  (void)period_s;
  if (program_->identification) {
    // Open loop: the excitation's pressure commands, then the same shaper, guard and fault path as a
    // controller's. The excited HCS is the telemetry's phase.
    phase_ = program_->identification->command_kpa(program_t_s_,
                                                   std::span<double>(law_command_kpa_.data(), hcs_count_));
    return;
  }
  const bool own = holding_own_plan_ || !program_->hold_plan;
  const control::ProgramPlan& plan = own ? *program_->plan : *program_->hold_plan;
  const double t_s = own ? program_t_s_ : static_cast<double>(now_ns_ - hold_start_ns_) * 1e-9;
  if (plan.input_failed()) {
    std::fill(law_command_kpa_.begin(), law_command_kpa_.end(), 0.0);
    trip(Fault::reference_file, 0, t_s);
    return;
  }
  if (options_.virtual_time) wait_for_plan(plan, t_s);
  sample_reference(t_s);
  // The plan's reference differs from the program's for a regulation in T (planned straight to its targets).
  const std::int64_t sample = plan.sample_at(t_s);
  for (std::size_t i = 0; i < hcs_count_; ++i) {
    const double z_mm = plan.reference_r_mm(i, sample);
    tracked_mm_[i] = std::isfinite(z_mm) ? z_mm : reference_[i].z_m * 1e3;
  }
  const control::ControlStatus result =
      controller_.update(plan, t_s, std::span<const double>(measurement_.position_mm.data(), hcs_count_),
                         std::span<const double>(applied_kpa_.data(), hcs_count_),
                         std::span<double>(law_command_kpa_.data(), hcs_count_));
  if (result == control::ControlStatus::plan_not_ready) {
    trip(plan.input_failed() ? Fault::reference_file : Fault::plan_behind, 0, t_s);
  } else if (result != control::ControlStatus::ok) {
    trip(Fault::estimator, 0, static_cast<double>(result));
  }
}

void ControlLoop::watch_saturation(bool actuating) noexcept {
  const SaturationEvents events =
      saturation_.update(std::span<const double>(command_kpa_.data(), hcs_count_), actuating);
  if (events.warn_hcs != 0 && services_.log != nullptr) {
    services_.log->post(messages::kSaturated,
                        {static_cast<double>(events.warn_hcs), saturation_.limit_kpa(events.warn_hcs - 1),
                         events.stretch_s, time_s_});
  }
  // Vented through the fault path from the next period on (this period's set-points are already written).
  if (events.fault_hcs != 0)
    trip(Fault::pressure_saturated, static_cast<uint32_t>(events.fault_hcs), events.stretch_s);
}

void ControlLoop::cycle(const service::TickInfo& tick) noexcept {
  const int64_t cycle_start_ns = exec_clock_ns();
  virtual_wait_ns_ = 0;
  const std::chrono::nanoseconds period{period_ns_};
  if (tick.missed_periods > 0) {
    // Skipped periods still pass for the simulated plant, with the last set-points held.
    hardware_.advance(std::chrono::nanoseconds{now_ns_ + period_ns_},
                      period * static_cast<int64_t>(tick.missed_periods));
    if (services_.log != nullptr)
      services_.log->post(messages::kMissed, {static_cast<double>(tick.missed_periods)});
  }
  now_ns_ = tick.scheduled_ns;
  time_s_ = static_cast<double>(now_ns_ - start_ns_) * 1e-9;
  period_index_ = (now_ns_ - start_ns_ + period_ns_ / 2) / period_ns_;
  const std::chrono::nanoseconds now{now_ns_};
  ++ticks_;

  // 1. Read.
  hardware_.read(now, measurement_);

  // 2. Commands from the socket: a new program first (arm may follow it), then one request.
  take_program();
  handle_request();

  // 3. Device health.
  uint32_t channel = 0;
  const FaultMask detected = device_faults(channel);
  if (state_ == State::self_test) {
    self_test_step(detected);
  } else if (detected != 0 && state_ != State::boot) {
    trip(lowest(detected), channel, 0.0);
    faults_ |= detected;
    status_.faults.set(faults_);
  }
  if (shutdown_requested()) {
    trip(Fault::signal, 0, 0.0);
    finished_ = true;
  }
  if (services_.exception != nullptr && services_.exception->load(std::memory_order_relaxed)) {
    trip(Fault::exception, 0, 0.0);
    finished_ = true;
  }
  if (options_.duration_s > 0.0 && time_s_ >= options_.duration_s) {
    if (is_actuating(state_)) apply(Event::disarm);
    finished_ = true;
  }

  // Program time and its end.
  if (state_ == State::running) {
    program_t_s_ = static_cast<double>(now_ns_ - program_start_ns_) * 1e-9;
    if (program_t_s_ >= program_->end_s) {
      if (services_.log != nullptr) {
        services_.log->post(messages::kProgramEnded, {program_t_s_, program_->holds_at_end() ? 1.0 : 0.0});
      }
      apply(Event::program_ended);
      phase_ = 0;
      if (state_ == State::hold && program_->hold_plan) {
        holding_own_plan_ = false;
        hold_start_ns_ = now_ns_;
      }
    }
  } else if (state_ == State::hold) {
    program_t_s_ = static_cast<double>(now_ns_ - program_start_ns_) * 1e-9;
  }

  // 4. Estimate and FH-SDRE gains.
  if (actuating()) run_controller(static_cast<double>(period_ns_) * 1e-9);

  // 5. Envelope guard, independent of the controller (and active in every state: a pressure
  // rising while vented is a stuck valve).
  if (guard_.check(std::span<const double>(measurement_.pressure_kpa.data(), hcs_count_),
                   std::span<const double>(measurement_.position_mm.data(), hcs_count_)) &&
      state_ != State::safe) {
    const EnvelopeTrip& t = guard_.trip();
    trip(t.cause, static_cast<uint32_t>(t.channel + 1), t.value);
  }

  // 6. Rate limit and saturation, the last stage before the DAC; vent outside running/hold.
  const std::span<double> command(command_kpa_.data(), hcs_count_);
  const bool actuating = this->actuating();
  if (actuating) {
    std::copy_n(law_command_kpa_.begin(), hcs_count_, command_kpa_.begin());
    shaper_.shape(command, static_cast<double>(period_ns_) * 1e-9);
  } else {
    shaper_.vent(command);
  }

  // 7. Write.
  write_failed_ = !hardware_.write(command, actuating, now);
  if (write_failed_ && actuating) {
    trip(Fault::actuation_missed, 0, 0.0);
    shaper_.vent(command);
    (void)hardware_.write(command, false, now);
  }
  applied_kpa_ = command_kpa_;
  watch_saturation(actuating);
  record_identification(actuating);

  // 8. Telemetry and status.
  if (hardware_.has_truth()) hardware_.truth(std::span<double>(truth_mm_.data(), hcs_count_));
  if (!actuating) {
    sample_reference(program_t_s_);
    for (std::size_t i = 0; i < hcs_count_; ++i) tracked_mm_[i] = reference_[i].z_m * 1e3;
  }
  const int64_t exec_ns = exec_clock_ns() - cycle_start_ns - virtual_wait_ns_;
  push_telemetry(tick, exec_ns);
  publish();

  // 9. Watchdog: only a loop that is on time and not in the safe state feeds it.
  const bool overran = tick.latency_ns + exec_ns > period_ns_;
  if (overran && services_.log != nullptr && !options_.virtual_time) {
    services_.log->post(messages::kOverrun,
                        {static_cast<double>(tick.latency_ns) * 1e-3, static_cast<double>(exec_ns) * 1e-3,
                         static_cast<double>(period_ns_) * 1e-3});
  }
  if (services_.notifier != nullptr && state_ != State::safe && (options_.virtual_time || !overran)) {
    (void)services_.notifier->kick_watchdog(service::monotonic_now_ns());
  }
  if (services_.timing != nullptr) services_.timing->record(tick, exec_ns);

  // 10. The period passes (simulated plant and mocks; nothing on the board).
  hardware_.advance(now, period);
}

void ControlLoop::record_identification(bool actuating) noexcept {
  IdentificationSampler* sampler = services_.identification_sampler;
  if (sampler == nullptr || !actuating || state_ != State::running || !program_->identification ||
      phase_ == 0)
    return;
  const std::size_t i = phase_ - 1U;
  sampler->record(phase_, program_t_s_, command_kpa_[i], measurement_.position_mm[i]);
}

int64_t ControlLoop::exec_clock_ns() const noexcept {
  // Real time: the deadline is on the wall clock, so everything until the cycle's end counts, also time
  // the thread spent preempted. Virtual time has no deadline and runs flat out, so the host takes the thread
  // off the CPU now and then (RT throttling of a SCHED_FIFO thread that never sleeps, other load); only the
  // cycle's own computation means anything there (README: "overrun").
  return options_.virtual_time ? service::thread_cpu_now_ns() : service::monotonic_now_ns();
}

void ControlLoop::push_telemetry(const service::TickInfo& tick, int64_t exec_ns) noexcept {
  record_.t_s = time_s_;
  record_.program_t_s = is_actuating(state_) ? program_t_s_ : 0.0;
  record_.state = state_;
  record_.valve_enable = actuating();
  record_.faults = faults_;
  record_.phase = is_actuating(state_) ? phase_ : 0;
  record_.marker = mailbox_.marker();
  status_.phase.set(record_.phase);
  for (std::size_t i = 0; i < hcs_count_; ++i) {
    record_.reference_mm[i] = tracked_mm_[i];
    record_.requested_mm[i] = reference_[i].z_m * 1e3;
    record_.measured_mm[i] = measurement_.position_mm[i];
    record_.estimate_mm[i] = actuating() ? controller_.estimate(i).r_mm : measurement_.position_mm[i];
    record_.true_mm[i] = truth_mm_[i];
    record_.command_kpa[i] = command_kpa_[i];
    record_.pressure_kpa[i] = measurement_.pressure_kpa[i];
    record_.saturated_s[i] = saturation_.saturated_s(i);
  }
  record_.latency_ns = tick.latency_ns;
  record_.exec_ns = exec_ns;
  record_.missed_periods = tick.missed_periods;
  record_.can_state = status_.can.state.get();
  record_.can_tx_errors = status_.can.tx_errors.get();
  record_.can_rx_errors = status_.can.rx_errors.get();
  record_.can_tx_enobufs = measurement_.can_tx_enobufs;
  if (services_.broadcast != nullptr) services_.broadcast->publish(record_);
  TelemetryWriter* writer = services_.telemetry;
  // Every period: the writer decimates ([telemetry] every), after the summary has seen the record.
  if (writer == nullptr) return;
  if (options_.virtual_time) {
    // Virtual time has no deadline to miss: wait for the writer instead of dropping, so a
    // simulated run's CSV is complete and deterministic. (Real time never waits.) The writer takes
    // every record, written or not; a writer stuck in a blocking write (a pipe nobody reads) is
    // left behind on shutdown, the record then dropped and counted.
    while (writer->queued() >= kTelemetryCapacity - 1 && !shutdown_requested()) {
      timespec pause{0, 200'000};
      ::nanosleep(&pause, nullptr);
    }
  }
  if (writer->push(record_)) {
    ++telemetry_pushed_;
  } else if (services_.log != nullptr) {
    services_.log->post(messages::kTelemetryDrop, {static_cast<double>(writer->dropped())});
  }
}

bool ControlLoop::shutdown_requested() const noexcept {
  return services_.shutdown != nullptr && services_.shutdown->load(std::memory_order_relaxed);
}

void ControlLoop::publish() noexcept {
  status_.ticks.set(ticks_);
  status_.time_s.set(time_s_);
  status_.program_time_s.set(record_.program_t_s);
  status_.valve_enable.set(record_.valve_enable);
  status_.telemetry_pushed.set(telemetry_pushed_);
  for (std::size_t i = 0; i < hcs_count_; ++i) {
    status_.reference_mm[i].set(record_.reference_mm[i]);
    status_.requested_mm[i].set(record_.requested_mm[i]);
    status_.position_mm[i].set(record_.measured_mm[i]);
    status_.estimate_mm[i].set(record_.estimate_mm[i]);
    status_.command_kpa[i].set(record_.command_kpa[i]);
    status_.pressure_kpa[i].set(record_.pressure_kpa[i]);
    status_.saturated_s[i].set(record_.saturated_s[i]);
    status_.saturated_for_s[i].set(saturation_.stretch_s(i));
  }
  status_.finished.set(finished_);
  if (services_.count_sampler != nullptr)
    services_.count_sampler->record(std::span<const uint16_t>(measurement_.counts.data(), hcs_count_));
}

void ControlLoop::finish(int64_t now_ns) noexcept {
  const std::span<double> command(command_kpa_.data(), hcs_count_);
  shaper_.vent(command);
  hardware_.vent_now(std::chrono::nanoseconds{now_ns});
  hardware_.stop();
  controller_.disarm();
  if (is_actuating(state_)) apply(Event::disarm);
  finished_ = true;
  status_.finished.set(true);
}

}  // namespace rispa::daemon
