// rispad: the RiSPA controller daemon. See firmware/rispad/README.md.
//   rispad --config FILE [--virtual-time] [--duration S] [--telemetry FILE] [--program JSON | --protocol
//   FILE]
//          [--socket PATH] [--set SECTION.KEY=VALUE ...]
//   rispad --check-config FILE [--protocol FILE] [--set SECTION.KEY=VALUE ...]
//   rispad --check-rt[=SECONDS] [--config FILE]
// Exit codes: 0 normal end, 1 fault or refused start, 2 usage or configuration error, 3 telemetry records
// lost.

#include <pthread.h>

#include <CLI/CLI.hpp>
#include <cstddef>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rispa/config/section_reader.hpp"
#include "rispa/daemon/check_rt.hpp"
#include "rispa/daemon/configuration.hpp"
#include "rispa/daemon/daemon.hpp"
#include "rispa/daemon/program.hpp"
#include "rispa/daemon/program_request.hpp"
#include "rispa/daemon/protocol.hpp"

namespace {

using rispa::daemon::kExitFault;
using rispa::daemon::kExitOk;
using rispa::daemon::kExitUsage;
constexpr double kDefaultCheckRtSeconds = 30.0;
constexpr double kMaxCheckRtSeconds = 3600.0;

// --protocol FILE, else [protocol] file, else none.
std::optional<rispa::daemon::Protocol> protocol_of(const rispa::daemon::Configuration& configuration,
                                                   const std::string& protocol_path) {
  const std::string& path = protocol_path.empty() ? configuration.daemon.protocol.file : protocol_path;
  if (path.empty()) return std::nullopt;
  return rispa::daemon::load_protocol(path, configuration);
}

int check_config(const std::string& path, const std::string& protocol_path,
                 const std::vector<std::string>& overrides) {
  const rispa::daemon::Configuration configuration = rispa::daemon::load_configuration(path, overrides);
  const auto& spec = configuration.daemon.program.spec;
  if (spec.kind != rispa::daemon::ProgramKind::none) {
    // The program's reference must load too (a trajectory file that is missing or out of the stroke).
    (void)rispa::daemon::ProgramBuilder(configuration).validate(spec);
  }
  const auto protocol = protocol_of(configuration, protocol_path);
  std::cout << path << ": ok (" << configuration.hcs_count() << " HCS, backend "
            << rispa::daemon::to_string(configuration.daemon.backend) << ", program "
            << rispa::daemon::to_string(spec.kind);
  if (protocol)
    std::cout << ", protocol " << protocol->file << ": " << protocol->phases.size() << " phases, "
              << protocol->total_s() << " s";
  std::cout << ")\n";
  return kExitOk;
}

// --check-rt: the configuration's [rt] and loop period when --config is given, the defaults otherwise.
int check_rt(const std::string& config_path, const std::string& seconds_text) {
  double seconds = kDefaultCheckRtSeconds;
  if (!seconds_text.empty()) {
    std::size_t used = 0;
    try {
      seconds = std::stod(seconds_text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != seconds_text.size() || !(seconds >= 0.0 && seconds <= kMaxCheckRtSeconds)) {
      std::cerr << "rispad: --check-rt: the measurement's duration must be 0 ... 3600 s\n";
      return kExitUsage;
    }
  }
  rispa::daemon::RtConfig rt;
  rispa::daemon::LoopConfig loop;
  if (!config_path.empty()) {
    const rispa::daemon::Configuration configuration = rispa::daemon::load_configuration(config_path);
    rt = configuration.daemon.rt;
    loop = configuration.daemon.loop;
  }
  return rispa::daemon::check_rt(rispa::service::live_system(), rt, loop.period_ns, seconds, std::cout);
}

}  // namespace

// mlockall(MCL_FUTURE) makes every thread's whole stack resident: at glibc's default of 8 MiB (from
// RLIMIT_STACK) the four threads alone would pin 32 MiB. The non-real-time threads need far less; the
// control thread prefaults [rt] prefault_stack_kib of it (at most 512 KiB, checked in section_parsers).
#if defined(__SANITIZE_THREAD__)
// ThreadSanitizer keeps its per-thread state in static TLS, which glibc carves out of the thread's
// stack mapping (most of a MiB): without more room the 256 KiB prefault overflows the stack.
constexpr std::size_t kThreadStackBytes = std::size_t{4} << 20;
#else
constexpr std::size_t kThreadStackBytes = std::size_t{1} << 20;
#endif

static void set_default_thread_stack() {
  pthread_attr_t attributes;
  if (pthread_attr_init(&attributes) != 0) return;
  if (pthread_attr_setstacksize(&attributes, kThreadStackBytes) == 0)
    (void)pthread_setattr_default_np(&attributes);
  pthread_attr_destroy(&attributes);
}

static int run(int argc, char** argv) {
  set_default_thread_stack();
  CLI::App app{"rispad: real-time FH-SDRE controller of the RiSPA soft gastric simulator"};
  std::string config_path;
  std::string check_path;
  std::string program_json;
  std::string protocol_path;
  std::vector<std::string> overrides;
  rispa::daemon::DaemonOptions options;
  bool virtual_time = false;
  auto* config_option = app.add_option("--config", config_path, "configuration file (TOML)");
  app.add_option("--check-config", check_path, "validate a configuration file and exit")
      ->excludes(config_option);
  app.add_flag("--virtual-time", virtual_time, "run on a virtual clock, as fast as the machine allows");
  app.add_option("--duration", options.duration_s, "end the run after this many seconds (virtual or real)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--telemetry", options.telemetry_path, "write per-period telemetry CSV to this file");
  app.add_option("--program", program_json,
                 R"(program replacing [program], as JSON, e.g. '{"type":"preset","name":"normal"}')");
  auto* program_option = app.get_option("--program");
  app.add_option("--protocol", protocol_path,
                 "protocol file (TOML [[phase]] entries) replacing [protocol] file")
      ->excludes(program_option);
  app.add_option("--socket", options.socket_path, "command socket path replacing [socket] path");
  app.add_option("--set", overrides,
                 "override one configuration value, e.g. controller.mode=sdre (repeatable)")
      ->allow_extra_args(false);  // one assignment per --set
  std::string check_rt_seconds;
  auto* check_rt_option =
      app.add_option(
             "--check-rt", check_rt_seconds,
             "report the machine's real-time readiness and measure wake-up latency for SECONDS (default 30)")
          ->expected(0, 1)
          ->excludes(app.get_option("--check-config"));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return app.exit(error) == 0 ? kExitOk : kExitUsage;
  }

  try {
    if (!check_path.empty()) return check_config(check_path, protocol_path, overrides);
    if (check_rt_option->count() > 0) return check_rt(config_path, check_rt_seconds);
    if (config_path.empty()) {
      std::cerr << "rispad: --config FILE or --check-config FILE is required\n";
      return kExitUsage;
    }
    const rispa::daemon::Configuration configuration =
        rispa::daemon::load_configuration(config_path, overrides);
    options.virtual_time = virtual_time || configuration.daemon.loop.virtual_time;
    if (options.duration_s == 0.0) options.duration_s = configuration.daemon.loop.duration_s;
    if (!program_json.empty()) {
      const nlohmann::json request = nlohmann::json::parse(program_json, nullptr, /*allow_exceptions=*/false);
      if (request.is_discarded()) {
        std::cerr << "rispad: --program: not valid JSON\n";
        return kExitUsage;
      }
      options.program =
          rispa::daemon::program_spec_from_json(request, configuration.hcs_count(), "--program");
      try {
        (void)rispa::daemon::ProgramBuilder(configuration)
            .validate(*options.program);  // the stroke, the plan's size
      } catch (const std::exception& error) {
        std::cerr << "rispad: --program: " << error.what() << '\n';
        return kExitUsage;
      }
    }
    if (program_json.empty()) options.protocol = protocol_of(configuration, protocol_path);
    rispa::daemon::install_signal_handlers();
    return rispa::daemon::run_daemon(configuration, options);
  } catch (const rispa::config::ConfigError& error) {
    std::cerr << "rispad: configuration error: " << error.what() << '\n';
    return kExitUsage;
  } catch (const std::exception& error) {
    std::cerr << "rispad: " << error.what() << '\n';
    return check_path.empty() ? kExitFault : kExitUsage;
  }
}

int main(int argc, char** argv) {
  // run() answers every failure after parsing itself; this catches what CLI11 throws while the options are
  // defined (a programming error) and a std::bad_alloc there.
  try {
    return run(argc, argv);
  } catch (const std::exception& error) {
    std::cerr << "rispad: " << error.what() << '\n';
    return kExitFault;
  }
}
