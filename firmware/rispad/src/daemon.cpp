#include "rispa/daemon/daemon.hpp"

#include <csignal>
#include <fstream>
#include <iostream>
#include <system_error>
#include <thread>

#include "rispa/control/excitation.hpp"
#include "rispa/daemon/can_bus_watch.hpp"
#include "rispa/daemon/check_rt.hpp"
#include "rispa/daemon/command_handler.hpp"
#include "rispa/daemon/control_loop.hpp"
#include "rispa/daemon/hardware_factory.hpp"
#include "rispa/daemon/marker_book.hpp"
#include "rispa/daemon/program.hpp"
#include "rispa/daemon/safety_hooks.hpp"
#include "rispa/daemon/signal_policy.hpp"
#include "rispa/daemon/sim_transports.hpp"
#include "rispa/daemon/subscriptions.hpp"
#include "rispa/daemon/telemetry_header.hpp"
#include "rispa/daemon/telemetry_record.hpp"
#include "rispa/daemon/telemetry_summary.hpp"
#include "rispa/service/command_server.hpp"
#include "rispa/service/log_channel.hpp"
#include "rispa/service/notifier.hpp"
#include "rispa/service/periodic_clock.hpp"
#include "rispa/service/rt_setup.hpp"
#include "rispa/service/runtime_dir.hpp"
#include "rispa/service/timing_stats.hpp"

namespace rispa::daemon {
namespace {

// Written by the signal handler, so globals (lock-free atomics are async-signal-safe).
std::atomic<bool> g_shutdown{false};  // NOLINT(cppcoreguidelines-avoid-non-const-global-variables)
// The first signal that asked to stop (0: none).
std::atomic<int> g_stop_signal{0};  // NOLINT(cppcoreguidelines-avoid-non-const-global-variables)

extern "C" void on_signal(int signal) {
  int none = 0;
  (void)g_stop_signal.compare_exchange_strong(none, signal, std::memory_order_relaxed);
  g_shutdown.store(true, std::memory_order_relaxed);
}

// One write per line: the main, runner and socket threads all log.
void log_line(const std::string& line) { std::cerr << ("rispad: " + line + '\n') << std::flush; }

std::unique_ptr<service::PeriodicClock> make_clock(bool virtual_time, int64_t period_ns) {
  if (virtual_time) return std::make_unique<service::VirtualClock>(period_ns, service::monotonic_now_ns());
  return std::make_unique<service::RealClock>(period_ns);
}

// Everything the control thread needs, alive for the whole run.
struct Runtime {
  const Configuration& configuration;
  DaemonOptions options;
  Mailbox mailbox;
  PublishedStatus status;
  std::atomic<bool> exception{false};
  std::unique_ptr<service::LogChannel> log;
  std::unique_ptr<DeviceHardware> hardware;
  std::unique_ptr<TelemetryWriter> telemetry;
  MarkerBook markers;
  std::unique_ptr<TelemetrySummary> summary;
  std::unique_ptr<service::TimingStats> timing;
  std::unique_ptr<CanBusWatch> can_watch;
  service::Notifier notifier;
  std::unique_ptr<service::PeriodicClock> clock;
  std::unique_ptr<ControlLoop> loop;
  std::unique_ptr<RecordBroadcast> broadcast = std::make_unique<RecordBroadcast>();  // for subscriptions
  CountSampler count_sampler;
  // The longest identify program's record: every HCS in turn, a period each (a little spare).
  IdentificationSampler identification_sampler{
      configuration.hcs_count() *
      (static_cast<std::size_t>(control::Excitation::duration_s() * 1e9 /
                                static_cast<double>(configuration.daemon.loop.period_ns)) +
       2)};
  service::RtReport rt_report;
  std::atomic<bool> rt_done{false};
  // The machine's real-time readiness (rispad --check-rt without the measurement), read once at start.
  nlohmann::json rt_readiness = service::to_json(
      service::check_rt_readiness(service::live_system(), rt_target(configuration.daemon.rt)));

  Runtime(const Configuration& c, DaemonOptions o) : configuration(c), options(std::move(o)) {}
};

// Virtual time has no deadline and runs as fast as the machine allows: a SCHED_FIFO thread that never sleeps
// would starve the plan builder and the telemetry writer it waits for (and every other process on its CPU,
// e.g. a second simulated rig), so it keeps the normal policy and no CPU pinning.
service::RtRequest control_thread_request(const Runtime& rt) {
  service::RtRequest request = rt_request(rt.configuration.daemon.rt);
  if (rt.options.virtual_time) {
    request.fifo_priority = 0;
    request.cpus.clear();
  }
  return request;
}

void control_thread(Runtime& rt) {
  try {
    rt.rt_report = service::setup_realtime_thread(control_thread_request(rt));
  } catch (const std::exception& error) {
    rt.rt_report.steps.push_back(service::RtStep{"setup", false, 0, error.what()});
  }
  rt.loop->set_rt_ok(rt.rt_report.all_ok());
  rt.rt_done.store(true, std::memory_order_release);
  rt.clock->restart();
  rt.loop->begin(rt.clock->now_ns());
  while (!rt.loop->finished()) rt.loop->cycle(rt.clock->wait_next());
  rt.loop->finish(rt.clock->now_ns());
}

std::string error_text(int error) { return std::generic_category().message(error); }

// Where every record went: written, dropped (the queue was full), lost (a write failed).
nlohmann::json telemetry_json(const TelemetryWriter* telemetry) {
  nlohmann::json out = {{"file", telemetry != nullptr ? telemetry->path() : ""},
                        {"written", telemetry != nullptr ? telemetry->written() : 0},
                        {"dropped", telemetry != nullptr ? telemetry->dropped() : 0},
                        {"lost", telemetry != nullptr ? telemetry->lost() : 0},
                        {"decimated", telemetry != nullptr ? telemetry->decimated() : 0},
                        {"files", telemetry != nullptr ? telemetry->files() : 0},
                        {"header_failed", telemetry != nullptr ? telemetry->header_failed() : false}};
  if (telemetry != nullptr && telemetry->last_error() != 0)
    out["error"] = error_text(telemetry->last_error());
  return out;
}

bool telemetry_failing(const TelemetryWriter& telemetry) {
  return telemetry.lost() > 0 || telemetry.header_failed();
}

// At the end of the run: a warning when the file misses records. Returns whether that makes the
// exit code kExitTelemetryLost: records lost to write errors always, queue drops only in virtual
// time (real time drops by design rather than wait; status and stats count them).
bool report_telemetry_loss(const TelemetryWriter& telemetry, bool virtual_time) {
  const uint64_t dropped = telemetry.dropped();
  const uint64_t lost = telemetry.lost();
  if (dropped == 0 && !telemetry_failing(telemetry)) return false;
  std::string line = "warning: telemetry " + telemetry.path() +
                     " is incomplete: " + std::to_string(telemetry.written()) + " records written, " +
                     std::to_string(dropped) + " dropped (queue full), " + std::to_string(lost) +
                     " lost to write errors";
  if (telemetry.header_failed()) line += ", header not written";
  if (telemetry.last_error() != 0) line += " (" + error_text(telemetry.last_error()) + ")";
  log_line(line);
  return telemetry_failing(telemetry) || (virtual_time && dropped > 0);
}

nlohmann::json status_extra(Runtime& rt) {
  nlohmann::json extra;
  extra["rt"] = rt.rt_report.to_json();
  extra["rt"]["policy"] =
      rt.configuration.daemon.rt.on_failure == RtFailurePolicy::refuse ? "refuse" : "degrade";
  extra["rt"]["readiness"] = rt.rt_readiness;
  extra["virtual_time"] = rt.options.virtual_time;
  extra["telemetry"] = telemetry_json(rt.telemetry.get());
  extra["watchdog"] = {{"enabled", rt.notifier.watchdog_enabled()}, {"kicks", rt.notifier.watchdog_kicks()}};
  extra["devices"] = rt.hardware->status();
  if (const auto* sim = dynamic_cast<const SimTransports*>(&rt.hardware->transports())) {
    extra["rig"] = {{"setpoints_raw", sim->rig_setpoints_raw()},
                    {"outputs_kpa", sim->rig_outputs_kpa()},
                    {"valve_enable", sim->rig_valve_enable()}};
  }
  return extra;
}

nlohmann::json stats(Runtime& rt) {
  nlohmann::json reply = rt.timing->snapshot().to_json();
  reply["telemetry_dropped"] = rt.telemetry ? rt.telemetry->dropped() : 0;
  reply["telemetry_lost"] = rt.telemetry ? rt.telemetry->lost() : 0;
  reply["log_dropped"] = rt.log->dropped();
  const PublishedCanBus& can = rt.status.can;
  reply["can"] = {{"interface", rt.configuration.daemon.valve_node.interface},
                  {"state", drivers::to_string(can.state.get())},
                  {"counters_known", can.counters_known.get()},
                  {"tx_errors", can.tx_errors.get()},
                  {"rx_errors", can.rx_errors.get()},
                  {"txqueuelen", can.txqueuelen.get()},
                  {"tx_enobufs", rt.hardware->can_tx_enobufs()}};
  return reply;
}

// The first write error, once (not once per record); also after a virtual-time run that ended
// before the supervising loop looked.
void log_telemetry_error_once(Runtime& rt, bool& logged) {
  if (logged || !rt.telemetry || !telemetry_failing(*rt.telemetry)) return;
  logged = true;
  log_line("telemetry: writing " + rt.telemetry->path() + " failed (" +
           error_text(rt.telemetry->last_error()) +
           "): records are being lost (counted in status telemetry.lost)");
}

// The phases the telemetry writer closed since the last call: logged, and the JSON file rewritten.
void report_summary(Runtime& rt, bool at_end) {
  if (!rt.summary) return;
  std::vector<std::string> lines = rt.summary->take_log_lines();
  if (at_end) lines.push_back(rt.summary->run_line());
  if (lines.empty()) return;
  for (const std::string& line : lines) log_line(line);
  const std::string path = summary_path(rt.telemetry->path());
  std::ofstream out(path, std::ios::trunc);
  nlohmann::json summary = rt.summary->to_json();
  summary["telemetry"] = rt.telemetry->path();
  summary["complete"] = at_end;
  out << summary.dump(2) << '\n';
  if (!out) log_line("summary: cannot write " + path);
}

void supervise(Runtime& rt, bool& telemetry_error_logged) {
  bool ready_sent = false;
  State last_state = State::boot;
  const auto started = std::chrono::steady_clock::now();
  double can_polled_s = -CanBusWatch::kPollIntervalS;
  while (!rt.status.finished.get()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    const double now_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    if (now_s - can_polled_s >= CanBusWatch::kPollIntervalS) {
      can_polled_s = now_s;
      const std::string warning = rt.can_watch->poll(now_s);
      if (!warning.empty()) log_line(warning);
    }
    rt.mailbox.collect_retired();  // the retire ring's one consumer (mailbox.hpp)
    log_telemetry_error_once(rt, telemetry_error_logged);
    report_summary(rt, false);
    const State state = rt.status.state.get();
    if (!ready_sent && (state == State::idle || state == State::running)) {
      ready_sent = true;
      service::Notifier::ready();
    }
    if (state != last_state) {
      last_state = state;
      service::Notifier::status(
          std::string("state ") + to_string(state) +
          (state == State::safe ? std::string(": ") + describe_faults(rt.status.faults.get()) : ""));
    }
  }
}

}  // namespace

std::string summary_path(const std::string& telemetry_path) { return telemetry_path + ".summary.json"; }

std::atomic<bool>& shutdown_flag() noexcept { return g_shutdown; }

int stop_signal() noexcept { return g_stop_signal.load(std::memory_order_relaxed); }

void install_signal_handlers() {
  for (int signal = 1; signal <= SIGRTMAX; ++signal) {
    struct sigaction action {};
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESTART;
    switch (signal_policy(signal)) {
      case SignalPolicy::stop:
        action.sa_handler = on_signal;
        break;
      case SignalPolicy::ignore:
        action.sa_handler = SIG_IGN;
        break;
      case SignalPolicy::crash:
        install_crash_handler(signal);
        continue;
      case SignalPolicy::keep:
        continue;
    }
    (void)sigaction(signal, &action, nullptr);
  }
}

int run_daemon(const Configuration& configuration, const DaemonOptions& options) {
  Runtime rt(configuration, options);
  rt.log = std::make_unique<service::LogChannel>(service::stderr_sink());
  rt.log->start();

  ProgramSpec spec = options.program ? *options.program : configuration.daemon.program.spec;
  std::unique_ptr<Program> program;
  try {
    rt.hardware = make_hardware(configuration);
    if (spec.kind != ProgramKind::none && !options.protocol) {
      const std::vector<double> rest(configuration.hcs_count(), 0.0);
      program = ProgramBuilder(configuration).build(spec, rest);
    }
  } catch (const std::exception& error) {
    log_line(std::string("cannot start: ") + error.what());
    return kExitFault;
  }
  for (const std::string& problem :
       rt.hardware->initialise(std::chrono::nanoseconds{service::monotonic_now_ns()})) {
    log_line("self-test: " + problem);
  }
  const std::string telemetry_path =
      options.telemetry_path.empty() ? configuration.daemon.telemetry.file : options.telemetry_path;
  try {
    if (!telemetry_path.empty()) {
      rt.summary =
          std::make_unique<TelemetrySummary>(configuration.hcs_count(), configuration.daemon.limits.p_max_kpa,
                                             configuration.daemon.loop.period_ns,
                                             static_cast<double>(configuration.daemon.loop.period_ns) * 1e-9);
      const RunDescription run{options.protocol ? nullptr : &spec,
                               options.protocol ? &*options.protocol : nullptr, options.virtual_time,
                               options.duration_s};
      rt.telemetry = std::make_unique<TelemetryWriter>(
          telemetry_path, telemetry_file_format(configuration, rt.hardware->has_truth(),
                                                TelemetryExtras{&rt.markers, rt.summary.get()},
                                                telemetry_preamble(configuration, run)));
    }
  } catch (const std::exception& error) {
    log_line(std::string("telemetry: ") + error.what());
    return kExitFault;
  }
  rt.timing = std::make_unique<service::TimingStats>(configuration.daemon.loop.period_ns);
  rt.can_watch = std::make_unique<CanBusWatch>(rt.hardware->transports().can_monitor(),
                                               configuration.daemon.valve_node.interface, rt.status.can);
  (void)rt.can_watch->poll(0.0);  // the first telemetry records carry a reading
  rt.clock = make_clock(options.virtual_time, configuration.daemon.loop.period_ns);

  DaemonCommands commands(
      configuration, rt.mailbox, rt.status, [&rt] { return status_extra(rt); }, [&rt] { return stats(rt); });
  commands.set_sim_faults(rt.hardware->transports().sim_fault_requests());
  if (auto* sim = dynamic_cast<SimTransports*>(&rt.hardware->transports())) sim->follow_program(&rt.status);
  commands.set_calibration_sampling(&rt.count_sampler, rt.hardware->transports().sim_hold_requests());
  commands.set_identification_sampling(&rt.identification_sampler);
  commands.set_log(log_line);
  if (rt.telemetry) commands.set_markers(&rt.markers);
  commands.protocols().set_summary(rt.summary.get());
  if (options.protocol) {
    try {
      program = commands.protocols().load(*options.protocol);  // its first phase, armed as [program] says
    } catch (const std::exception& error) {
      log_line(std::string("cannot start the protocol: ") + error.what());
      return kExitFault;
    }
  }

  LoopServices services{rt.log.get(),       rt.telemetry.get(), &rt.notifier,
                        rt.timing.get(),    &g_shutdown,        &rt.exception,
                        rt.broadcast.get(), &rt.count_sampler,  &rt.identification_sampler};
  LoopOptions loop_options;
  loop_options.duration_s = options.duration_s;
  loop_options.arm_at_start = configuration.daemon.program.arm_at_start;
  loop_options.virtual_time = options.virtual_time;
  rt.loop = std::make_unique<ControlLoop>(configuration, *rt.hardware, rt.mailbox, rt.status, services,
                                          loop_options, std::move(program));
  set_last_resort_hardware(rt.hardware.get());

  std::thread thread(control_thread, std::ref(rt));
  while (!rt.rt_done.load(std::memory_order_acquire))
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  if (rt.rt_report.all_ok()) {
    log_line(rt.rt_report.summary());  // "real-time set-up ok: ..."
  } else {
    const bool refuse = configuration.daemon.rt.on_failure == RtFailurePolicy::refuse;
    log_line(std::string(refuse ? "error" : "warning") + ": real-time set-up failed (" +
             rt.rt_report.summary() + (refuse ? "): refusing to arm" : "): running degraded"));
  }

  const double loop_hz = 1e9 / static_cast<double>(configuration.daemon.loop.period_ns);
  SubscriptionOptions subscription_options;
  subscription_options.loop_hz = loop_hz;
  subscription_options.hcs_count = configuration.hcs_count();
  // Status lines are the status command's reply (under its lock, as on the socket) and the loop timing.
  SubscriptionServer subscriptions(
      *rt.broadcast,
      [&commands, &rt] {
        nlohmann::json status = commands.handle("status", nlohmann::json::object()).reply;
        status["stats"] = stats(rt);
        return status;
      },
      subscription_options);
  SubscribingCommands socket_commands(commands, subscriptions, loop_hz);
  std::unique_ptr<service::CommandServer> server;
  try {
    service::CommandServerOptions server_options;
    server_options.socket_path =
        options.socket_path.empty() ? configuration.daemon.socket.path : options.socket_path;
    server_options.socket_path = service::resolve_socket_path(server_options.socket_path);  // runtime_dir.hpp
    server_options.mode = static_cast<mode_t>(configuration.daemon.socket.mode);
    server_options.max_request_bytes =
        static_cast<std::size_t>(configuration.daemon.socket.max_request_bytes);
    server_options.idle_timeout = std::chrono::seconds(configuration.daemon.socket.idle_timeout_s);
    server_options.commands.emplace_back("subscribe");
    server_options.commands.emplace_back("identify");
    server_options.commands.emplace_back("reload-model");
    server = std::make_unique<service::CommandServer>(server_options, socket_commands);
  } catch (const std::exception& error) {
    // The loop keeps the rig vented; without a socket nobody could arm or stop it, so end.
    log_line(std::string("command socket: ") + error.what());
    rt.exception.store(true);
  }

  bool telemetry_error_logged = false;
  try {
    supervise(rt, telemetry_error_logged);
  } catch (const std::exception& error) {
    log_line(std::string("exception on the main thread: ") + error.what());
    rt.exception.store(true);
  }
  thread.join();
  set_last_resort_hardware(nullptr);
  service::Notifier::stopping();
  if (server) server->stop();
  subscriptions.stop();  // subscribers see the end of the stream: rispad is gone
  if (rt.telemetry) rt.telemetry->stop();
  if (rt.summary) rt.summary->finish();
  report_summary(rt, true);
  log_telemetry_error_once(rt, telemetry_error_logged);
  const bool telemetry_lost = rt.telemetry && report_telemetry_loss(*rt.telemetry, options.virtual_time);
  const nlohmann::json final_status = commands.status();
  rt.log->stop();
  if (const int signal = stop_signal(); signal != 0) log_line("stopped by signal " + signal_name(signal));
  log_line("ended in state " + final_status["state"].get<std::string>() +
           (rt.loop->faults() != 0 ? " (faults: " + describe_faults(rt.loop->faults()) + ")" : ""));
  if (rt.loop->ended_in_fault() || server == nullptr) return kExitFault;
  return telemetry_lost ? kExitTelemetryLost : kExitOk;
}

}  // namespace rispa::daemon
