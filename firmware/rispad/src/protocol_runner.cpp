#include "rispa/daemon/protocol_runner.hpp"

#include <array>
#include <cmath>
#include <cstddef>
#include <numeric>

#include "rispa/daemon/telemetry_summary.hpp"
#include "rispa/service/command_server.hpp"

namespace rispa::daemon {
namespace {

// Program ids share a word with the start period (published_status.hpp): 24 bits, never 0.
constexpr uint32_t kMaxProgramId = (uint32_t{1} << (64 - kStartedPeriodBits)) - 1;

const char* to_string_stage(int stage) {
  static constexpr std::array<const char*, 5> kNames = {"none", "waiting_for_arm", "running", "paused",
                                                        "ended"};
  return kNames[static_cast<std::size_t>(stage)];
}

}  // namespace

ProtocolRunner::ProtocolRunner(const Configuration& configuration, Mailbox& mailbox,
                               const PublishedStatus& status, std::mutex& mailbox_mutex,
                               const std::atomic<uint64_t>& operator_stops, Hooks hooks)
    : configuration_(configuration),
      mailbox_(mailbox),
      status_(status),
      mailbox_mutex_(mailbox_mutex),
      operator_stops_(operator_stops),
      hooks_(std::move(hooks)),
      builder_(configuration),
      period_s_(static_cast<double>(configuration.daemon.loop.period_ns) * 1e-9) {
  thread_ = std::thread([this] { run(); });
}

ProtocolRunner::~ProtocolRunner() {
  {
    const std::lock_guard lock(queue_mutex_);
    quit_ = true;
  }
  wake_.notify_all();
  thread_.join();
  for (Job& job : queue_) job.reply.set_value(error("rispad is ending"));
}

std::future<nlohmann::json> ProtocolRunner::command(ProtocolCommand command, std::optional<Protocol> protocol,
                                                    uint64_t stops_seen) {
  std::future<nlohmann::json> reply;
  {
    const std::lock_guard lock(queue_mutex_);
    queue_.push_back(Job{command, std::move(protocol), stops_seen, {}});
    reply = queue_.back().reply.get_future();
  }
  wake_.notify_all();
  return reply;
}

void ProtocolRunner::run() {
  for (;;) {
    std::deque<Job> jobs;
    {
      std::unique_lock lock(queue_mutex_);
      wake_.wait_for(lock, std::chrono::milliseconds(2), [this] { return quit_ || !queue_.empty(); });
      if (quit_) return;
      jobs.swap(queue_);
    }
    for (Job& job : jobs) {
      nlohmann::json reply;
      try {
        reply = execute(job);
      } catch (const std::exception& error) {
        end(std::string("error: ") + error.what());
        reply = service::error_reply(error.what());
      }
      job.reply.set_value(std::move(reply));
    }
    try {
      step();
    } catch (const std::exception& error) {
      if (hooks_.log) hooks_.log(std::string("protocol: ") + error.what() + ": the protocol ends here");
      end(std::string("error: ") + error.what());
    }
  }
}

nlohmann::json ProtocolRunner::execute(Job& job) {
  (void)follow_loop();
  switch (job.command) {
    case ProtocolCommand::start:
      return start(std::move(*job.protocol), job.stops_seen);
    case ProtocolCommand::pause:
      return pause();
    case ProtocolCommand::resume:
      return resume();
    case ProtocolCommand::skip:
      return skip();
    case ProtocolCommand::abort:
      return abort("aborted by the operator");
    case ProtocolCommand::operator_stopped:
      if (stage_ != Stage::none && stage_ != Stage::ended) end("stopped by the operator (stop or disarm)");
      return {{"ok", true}};
  }
  return error("unknown protocol command");
}

nlohmann::json ProtocolRunner::error(const std::string& message) const {
  nlohmann::json reply = service::error_reply(message);
  reply["state"] = to_string(status_.state.get());
  return reply;
}

int64_t ProtocolRunner::period_now() const { return std::llround(status_.time_s.get() / period_s_); }

std::vector<double> ProtocolRunner::here_mm() const {
  const bool actuating = is_actuating(status_.state.get()) && status_.valve_enable.get();
  const auto& values = actuating ? status_.requested_mm : status_.position_mm;
  std::vector<double> out;
  for (std::size_t i = 0; i < configuration_.hcs_count(); ++i) out.push_back(values[i].get());
  return out;
}

int64_t ProtocolRunner::end_period(const Slot& slot) const {
  const double duration_s = protocol_.phases[slot.phase].duration_s;
  return slot.start_period + std::llround((duration_s - slot.offset_s) / period_s_);
}

std::optional<ProtocolRunner::Slot> ProtocolRunner::following(const Slot& slot) const {
  Slot next;
  next.phase = slot.phase;
  next.iteration = slot.iteration + 1;
  if (next.iteration >= protocol_.phases[slot.phase].repeat) {
    next.phase = slot.phase + 1;
    next.iteration = 0;
  }
  if (next.phase >= protocol_.phases.size()) return std::nullopt;
  next.start_mm = slot.end_mm;
  return next;
}

std::unique_ptr<Program> ProtocolRunner::build(Slot& slot, bool rearm) const {
  const ProtocolPhase& phase = protocol_.phases[slot.phase];
  const bool last = slot.phase + 1 == protocol_.phases.size() && slot.iteration + 1 == phase.repeat;
  ProgramSpec spec = phase.spec;
  spec.duration_s = phase.duration_s;
  // Between phases the end only matters when the next one is late: then hold. The last one ends as
  // [program] on_end says (a rest at the end stays vented: idle).
  spec.on_end =
      !last ? ProgramEnd::hold
            : (spec.kind == ProgramKind::rest ? ProgramEnd::idle : configuration_.daemon.program.spec.on_end);
  if (phase.from_rest) slot.start_mm.assign(configuration_.hcs_count(), 0.0);
  if (slot.start_mm.size() != configuration_.hcs_count())
    slot.start_mm.assign(configuration_.hcs_count(), 0.0);
  auto program = builder_.build(spec, slot.start_mm);
  program->phase = static_cast<uint16_t>(slot.phase + 1);
  program->vented = spec.kind == ProgramKind::rest;
  program->rearm = rearm || phase.from_rest;
  program->start_t_s = slot.offset_s;
  if (following(slot))
    program->successor_after_periods = std::llround((phase.duration_s - slot.offset_s) / period_s_);
  uint32_t id = next_id_.fetch_add(1);
  if (id > kMaxProgramId) {  // wraps long after the older ids are gone
    next_id_.store(2);
    id = 1;
  }
  program->id = id;
  slot.id = id;
  slot.vented = program->vented;
  slot.started = false;
  slot.end_mm = program->vented ? std::vector<double>(configuration_.hcs_count(), 0.0)
                                : builder_.reference_mm_at(*program, phase.duration_s);
  return program;
}

std::unique_ptr<Program> ProtocolRunner::hold_here(bool vented, bool in_phase) const {
  const auto here = here_mm();
  auto program = builder_.transition(here, here, 0.2, vented ? ProgramKind::rest : ProgramKind::hold);
  program->enter_hold = true;
  program->vented = vented;
  program->phase = in_phase ? static_cast<uint16_t>(current_.phase + 1) : 0;
  return program;
}

bool ProtocolRunner::post(std::unique_ptr<Program> program) {
  const std::lock_guard lock(mailbox_mutex_);
  if (operator_stops_.load(std::memory_order_relaxed) != stops_at_start_) return false;
  mailbox_.post_program(std::move(program));
  return true;
}

void ProtocolRunner::end(const std::string& reason) {
  mailbox_.expect_successors(false);
  const std::lock_guard lock(mutex_);
  if (stage_ != Stage::none && stage_ != Stage::ended && hooks_.log)
    hooks_.log("protocol " + protocol_.file + ": " + reason);
  stage_ = Stage::ended;
  end_reason_ = reason;
  next_.reset();
}

std::unique_ptr<Program> ProtocolRunner::load(Protocol protocol) {
  const std::lock_guard lock(mutex_);
  protocol_ = std::move(protocol);
  Slot first;
  auto program = build(first, true);
  current_ = first;
  next_.reset();
  stage_ = Stage::waiting;
  mailbox_.expect_successors(true);
  stops_at_start_ = operator_stops_.load(std::memory_order_relaxed);
  paused_periods_ = 0;
  if (summary_ != nullptr) {
    std::vector<std::string> names;
    for (const auto& phase : protocol_.phases) names.push_back(phase.name);
    summary_->set_phase_names(std::move(names));
  }
  return program;
}

nlohmann::json ProtocolRunner::start(Protocol protocol, uint64_t stops_seen) {
  const State state = status_.state.get();
  if (state != State::idle && state != State::hold && state != State::running) {
    return error("not allowed in the current state");
  }
  if (stage_ == Stage::running || stage_ == Stage::paused)
    return error("a protocol is running: abort it first");
  {
    const std::lock_guard lock(mutex_);
    protocol_ = std::move(protocol);
  }
  Slot first;
  first.start_mm = here_mm();
  auto program = build(first, !status_.valve_enable.get());
  const std::lock_guard mailbox_lock(mailbox_mutex_);
  if (operator_stops_.load(std::memory_order_relaxed) != stops_seen) {
    return error("cancelled: a stop or disarm arrived while it was being built");
  }
  mailbox_.post_program(std::move(program));
  mailbox_.expect_successors(true);
  {
    const std::lock_guard lock(mutex_);
    current_ = first;
    next_.reset();
    stage_ = Stage::waiting;
    stops_at_start_ = stops_seen;
    paused_periods_ = 0;
    end_reason_.clear();
  }
  if (summary_ != nullptr) {
    std::vector<std::string> names;
    for (const auto& phase : protocol_.phases) names.push_back(phase.name);
    summary_->set_phase_names(std::move(names));
  }
  if (status_.state.get() == State::idle) {
    nlohmann::json armed = hooks_.request(Request::arm);
    if (!armed.value("ok", false)) {
      end("not armed: " + armed.value("error", std::string("?")));
      return armed;
    }
  }
  return {{"ok", true},
          {"protocol", protocol_.file},
          {"phases", protocol_.phases.size()},
          {"duration_s", protocol_.total_s()},
          {"state", to_string(status_.state.get())}};
}

bool ProtocolRunner::follow_loop() {
  {
    // load() writes from the main thread: the first look is under the lock (and orders what follows).
    const std::lock_guard lock(mutex_);
    if (stage_ == Stage::none || stage_ == Stage::ended) return false;
  }
  const State state = status_.state.get();
  if (state == State::safe) {
    end("ended by a fault (safe state)");
    return false;
  }
  const uint64_t word = status_.started_program.get();
  const uint32_t id = started_program_id(word);
  const std::lock_guard lock(mutex_);
  if (next_ && id == next_->id) {
    current_ = *next_;
    next_.reset();
  } else if (current_.started || id != current_.id || !is_actuating(state)) {
    return true;
  }
  current_.started = true;
  current_.start_period = started_program_period(word);
  if (stage_ == Stage::waiting) {
    stage_ = Stage::running;
    protocol_start_period_ = current_.start_period;
  }
  return true;
}

void ProtocolRunner::step() {
  if (!follow_loop()) return;
  if (stage_ != Stage::running || !current_.started || next_) return;
  const State state = status_.state.get();
  std::optional<Slot> next = following(current_);
  if (!next) {
    // The last phase's program ends by itself (on_end); the protocol is over then.
    if (period_now() >= end_period(current_) || state == State::idle) end("finished");
    return;
  }
  const int64_t start_period = end_period(current_);
  auto program = build(*next, current_.vented);
  program->start_period = start_period;
  if (!post(std::move(program))) {
    end("stopped by the operator (stop or disarm)");
    return;
  }
  const std::lock_guard lock(mutex_);
  next_ = std::move(next);
}

// Why pause or skip cannot act yet. A protocol that is waiting has been accepted but its first phase has not
// begun: until `arm` (loaded at start), or for the plan build of a `protocol start`.
nlohmann::json ProtocolRunner::not_running_error() const {
  if (stage_ != Stage::waiting) return error("no protocol is running");
  if (status_.state.get() == State::idle)
    return error("the protocol waits for arm: its first phase has not begun");
  return error("the protocol is starting: its first phase has not begun, try again in a moment");
}

nlohmann::json ProtocolRunner::pause() {
  if (stage_ == Stage::paused) return error("the protocol is paused already");
  if (stage_ != Stage::running) return not_running_error();
  if (!current_.started) return error("the phase has not started yet");
  const double program_t_s = status_.program_time_s.get();
  if (!post(hold_here(current_.vented, true))) {
    end("stopped by the operator (stop or disarm)");
    return error("cancelled: a stop or disarm arrived");
  }
  const std::lock_guard lock(mutex_);
  next_.reset();  // replaced in the mailbox by the hold
  paused_t_s_ = std::min(program_t_s, protocol_.phases[current_.phase].duration_s);
  pause_started_period_ = period_now();
  stage_ = Stage::paused;
  return {{"ok", true}, {"state", "hold"}, {"paused", true}, {"phase_t_s", paused_t_s_}};
}

nlohmann::json ProtocolRunner::resume() {
  if (stage_ != Stage::paused) return error("the protocol is not paused");
  Slot slot = current_;
  slot.offset_s = paused_t_s_;
  auto program = build(slot, false);
  if (!post(std::move(program))) {
    end("stopped by the operator (stop or disarm)");
    return error("cancelled: a stop or disarm arrived");
  }
  const std::lock_guard lock(mutex_);
  current_ = slot;
  paused_periods_ += period_now() - pause_started_period_;
  stage_ = Stage::running;
  return {{"ok", true}, {"state", "running"}, {"paused", false}, {"phase_t_s", paused_t_s_}};
}

nlohmann::json ProtocolRunner::skip() {
  if (stage_ != Stage::running && stage_ != Stage::paused) return not_running_error();
  std::optional<Slot> next = following(current_);
  if (!next) return abort("the last phase was skipped");
  next->start_mm = here_mm();
  auto program = build(*next, current_.vented || !status_.valve_enable.get());
  if (!post(std::move(program))) {
    end("stopped by the operator (stop or disarm)");
    return error("cancelled: a stop or disarm arrived");
  }
  const std::lock_guard lock(mutex_);
  if (stage_ == Stage::paused) paused_periods_ += period_now() - pause_started_period_;
  current_ = *next;
  next_.reset();
  stage_ = Stage::running;
  return {{"ok", true}, {"phase", current_.phase + 1}, {"name", protocol_.phases[current_.phase].name}};
}

nlohmann::json ProtocolRunner::abort(const std::string& reason) {
  if (stage_ == Stage::none || stage_ == Stage::ended) return error("no protocol is running");
  const bool actuating = is_actuating(status_.state.get());
  nlohmann::json reply = {{"ok", true}};
  if (actuating && configuration_.daemon.program.spec.on_end == ProgramEnd::hold) {
    if (!post(hold_here(current_.vented, false))) reply = error("cancelled: a stop or disarm arrived");
  } else if (actuating) {
    const std::lock_guard lock(mailbox_mutex_);
    reply = hooks_.request(Request::disarm);
  }
  end(reason);
  reply["state"] = to_string(status_.state.get());
  return reply;
}

bool ProtocolRunner::active() const {
  const std::lock_guard lock(mutex_);
  return stage_ == Stage::waiting || stage_ == Stage::running || stage_ == Stage::paused;
}

bool ProtocolRunner::waiting_for_arm() const {
  const std::lock_guard lock(mutex_);
  return stage_ == Stage::waiting;
}

nlohmann::json ProtocolRunner::status() const {
  const std::lock_guard lock(mutex_);
  if (stage_ == Stage::none) return nullptr;
  const ProtocolPhase& phase = protocol_.phases[current_.phase];
  const int64_t now = period_now();
  double repetition_s = current_.offset_s;
  if (stage_ == Stage::paused) {
    repetition_s = paused_t_s_;
  } else if (current_.started && stage_ == Stage::running) {
    repetition_s += static_cast<double>(now - current_.start_period) * period_s_;
  }
  repetition_s = std::clamp(repetition_s, 0.0, phase.duration_s);
  const double phase_elapsed_s = current_.iteration * phase.duration_s + repetition_s;
  double later_s = 0.0;
  for (std::size_t i = current_.phase + 1; i < protocol_.phases.size(); ++i)
    later_s += protocol_.phases[i].total_s();
  double protocol_elapsed_s = 0.0;
  if (stage_ != Stage::waiting) {
    const int64_t paused = paused_periods_ + (stage_ == Stage::paused ? now - pause_started_period_ : 0);
    protocol_elapsed_s = static_cast<double>(now - protocol_start_period_ - paused) * period_s_;
  }
  const bool ended = stage_ == Stage::ended;
  nlohmann::json out = {
      {"file", protocol_.file},
      {"stage", to_string_stage(static_cast<int>(stage_))},
      {"paused", stage_ == Stage::paused},
      {"phase", {{"index", current_.phase + 1}, {"name", phase.name}, {"type", to_string(phase.spec.kind)}}},
      {"phase_count", protocol_.phases.size()},
      {"repeat", {{"iteration", current_.iteration + 1}, {"of", phase.repeat}}},
      {"phase_elapsed_s", phase_elapsed_s},
      {"phase_remaining_s", ended ? 0.0 : phase.total_s() - phase_elapsed_s},
      {"protocol_elapsed_s", protocol_elapsed_s},
      {"protocol_remaining_s", ended ? 0.0 : phase.total_s() - phase_elapsed_s + later_s},
      {"duration_s", protocol_.total_s()}};
  if (ended) out["ended"] = end_reason_;
  return out;
}

}  // namespace rispa::daemon
