// rispactl: sends one command to rispad over its Unix socket and prints the JSON reply.
// Exit status: 0 the reply says ok, 1 an error reply, 2 a usage or connection problem.

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>
#include <system_error>
#include <vector>

#include "calibrate_sensors.hpp"
#include "identify_rig.hpp"
#include "requests.hpp"
#include "rispa/service/command_client.hpp"
#include "watch.hpp"

namespace {

constexpr int kOk = 0;
constexpr int kErrorReply = 1;
constexpr int kUsageOrConnection = 2;

bool reply_ok(const nlohmann::json& reply) {
  const auto ok = reply.find("ok");
  return ok != reply.end() && ok->is_boolean() && ok->get<bool>();
}

int print_reply(const nlohmann::json& reply) {
  std::cout << reply.dump(2) << std::endl;
  return reply_ok(reply) ? kOk : kErrorReply;
}

// `rispactl stream` without values: one request per input line, a reply printed for each.
int stream_stdin(rispa::service::CommandClient& client) {
  int status = kOk;
  std::string line;
  while (std::getline(std::cin, line)) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (print_reply(client.request(rispa::ctl::stream_request_from_line(line))) != kOk) status = kErrorReply;
  }
  return status;
}

int run(int argc, char** argv) {
  CLI::App app{"rispactl: control the RiSPA daemon (rispad) through its command socket"};
  std::string socket_path = "/run/rispa/rispad.sock";
  // program, stream and arm build the controller's plan before rispad replies: a long trajectory
  // takes seconds on a loaded board, and giving up early would hide that it loads after all.
  int timeout_ms = 5000;
  constexpr int kBuildTimeoutMs = 30000;
  app.add_option("--socket", socket_path, "command socket of rispad")->capture_default_str();
  auto* timeout_option =
      app.add_option("--timeout-ms", timeout_ms, "how long to wait for a reply (program, stream, arm: 30000)")
          ->check(CLI::PositiveNumber)
          ->capture_default_str();
  app.require_subcommand(1);
  for (const char* name : {"status", "stats", "arm", "disarm", "stop", "reset"}) app.add_subcommand(name);
  app.get_subcommand("status")->description("state, faults, real-time report");
  app.get_subcommand("stats")->description(
      "timing statistics (latency and execution histograms), telemetry drops, the CAN bus's state and "
      "counters");
  app.get_subcommand("arm")->description("start controlling from the measured state");
  app.get_subcommand("disarm")->description("vent and stop controlling");
  app.get_subcommand("stop")->description("stop the running program (hold the last reference)");
  app.get_subcommand("reset")->description("clear a latched trip");
  std::vector<std::string> program_args;
  app.add_subcommand("program", "load a motility program: TYPE key=value... or a JSON object")
      ->add_option("args", program_args, "e.g. peristalsis frequency_hz=0.05 amplitude_mm=15")
      ->required();
  std::vector<std::string> inject_args;
  app.add_subcommand("inject",
                     "simulated rig only: inject a device fault (FAULT [hcs=N] [at_s=T: when the program "
                     "clock reaches T s]; `inject list` names them)")
      ->add_option("args", inject_args, "e.g. sensor_stuck hcs=2")
      ->required();
  std::vector<std::string> protocol_args;
  app.add_subcommand(
         "protocol",
         "run a protocol of timed phases: start FILE | pause | resume | skip | abort | check FILE")
      ->add_option("args", protocol_args, "e.g. start config/protocols/healthy_then_pathological.toml")
      ->required();
  std::string mark_text;
  app.add_subcommand("mark", "write a time-stamped marker into the telemetry (at most 120 bytes)")
      ->add_option("text", mark_text, "e.g. \"meal added\"")
      ->required();
  rispa::commissioning::CalibrateSensorsOptions calibration;
  auto* calibrate =
      app.add_subcommand("calibrate", "commissioning: calibrate the rig (rispad idle and healthy)");
  calibrate->require_subcommand(1);
  auto* sensors = calibrate->add_subcommand(
      "sensors",
      "fit every sensor's counts-to-mm curve at gauge positions; write and include calibration.toml");
  sensors
      ->add_option("--points", calibration.points_mm, "gauge positions in mm (default: 11 over the stroke)")
      ->delimiter(',');
  sensors->add_option("--samples", calibration.samples, "counts averaged per point")
      ->check(CLI::Range(10, 1000))
      ->capture_default_str();
  sensors->add_option("--settle-s", calibration.settle_s, "wait before collecting a point")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  sensors
      ->add_option("--max-noise-counts", calibration.thresholds.max_noise_counts,
                   "reject a point whose counts' standard deviation is larger")
      ->capture_default_str();
  sensors
      ->add_option("--max-drift-counts", calibration.thresholds.max_drift_counts,
                   "reject a point whose mean moves more from its first to its last third")
      ->capture_default_str();
  sensors->add_option("--output", calibration.output,
                      "only write this file (default: calibration.toml beside rispad's configuration, "
                      "which then includes it)");
  bool non_interactive = false;
  sensors->add_flag("--non-interactive", non_interactive,
                    "never prompt (scripts: the gauge blocks are in place when each point is collected)");
  rispa::commissioning::IdentifyRigOptions identification;
  auto* identify = app.add_subcommand(
      "identify",
      "commissioning: identify each HCS's k, c and tau open loop (rispad idle and healthy); write and "
      "include identified_model.toml");
  identify->add_option("--hcs", identification.hcs, "N (1-based) or all")->capture_default_str();
  identify->add_option("--output", identification.output,
                       "only write this file (default: identified_model.toml beside rispad's configuration, "
                       "which then includes it)");
  identify->add_option("--json", identification.json, "also write the report as JSON here");
  identify->add_option("--record", identification.record,
                       "also write the record as CSV here (for scripts/identification_bode.py)");
  app.add_subcommand("reload-model",
                     "read the configuration's model again (with its includes) and plan on it from the next "
                     "arm (rispad disarmed)");
  std::vector<std::string> stream_args;
  app.add_subcommand("stream", "send reference values (key=value... or lines from stdin)")
      ->add_option("args", stream_args, "e.g. z_mm=1,2,3,4,5");

  double watch_rate_hz = 0.0;
  std::vector<std::string> watch_fields;
  uint64_t watch_count = 0;
  auto* watch_command =
      app.add_subcommand("watch", "stream samples and status lines (JSON) until interrupted");
  watch_command->add_option("--rate", watch_rate_hz, "samples per second (default: every period)")
      ->check(CLI::PositiveNumber);
  watch_command->add_option("--fields", watch_fields, "e.g. position_mm,reference_mm,command_kpa")
      ->delimiter(',');
  watch_command->add_option("--count", watch_count, "stop after this many samples (default: never)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    const int code = app.exit(error);
    return code == 0 ? kOk : kUsageOrConnection;  // --help is not an error
  }

  const std::string cmd = app.get_subcommands().front()->get_name();
  try {
    if (cmd == "watch") return rispa::ctl::watch(socket_path, watch_rate_hz, watch_fields, watch_count);
    if (cmd == "calibrate") {
      // Each point collects for about (settle + samples) periods: a generous reply timeout.
      constexpr int kCalibrationTimeoutMs = 120000;
      calibration.interactive = !non_interactive;
      rispa::service::CommandClient client(
          socket_path,
          std::chrono::milliseconds(timeout_option->count() != 0 ? timeout_ms : kCalibrationTimeoutMs));
      return rispa::commissioning::calibrate_sensors(
                 [&client](const nlohmann::json& request) { return client.request(request); }, calibration,
                 std::cin, std::cout) == 0
                 ? kOk
                 : kErrorReply;
    }
    if (cmd == "identify") {
      // Each reply is short (the record comes in pieces); the run itself is polled for.
      rispa::service::CommandClient client(socket_path, std::chrono::milliseconds(timeout_ms));
      return rispa::commissioning::identify_rig(
                 [&client](const nlohmann::json& request) { return client.request(request); }, identification,
                 std::cout) == 0
                 ? kOk
                 : kErrorReply;
    }
    nlohmann::json request;
    const bool from_stdin = cmd == "stream" && stream_args.empty();
    if (cmd == "program") {
      request = rispa::ctl::program_request(program_args);
    } else if (cmd == "protocol") {
      request = rispa::ctl::protocol_request(protocol_args);
    } else if (cmd == "mark") {
      request = {{"cmd", "mark"}, {"text", mark_text}};
    } else if (cmd == "inject") {
      request = rispa::ctl::inject_request(inject_args);
    } else if (cmd == "stream" && !from_stdin) {
      request = rispa::ctl::stream_request(stream_args);
    } else {
      request = rispa::ctl::simple_request(cmd);
    }
    const bool builds =
        cmd == "program" || cmd == "stream" || cmd == "arm" || cmd == "protocol" || cmd == "reload-model";
    if (builds && timeout_option->count() == 0) timeout_ms = kBuildTimeoutMs;
    rispa::service::CommandClient client(socket_path, std::chrono::milliseconds(timeout_ms));
    return from_stdin ? stream_stdin(client) : print_reply(client.request(request));
  } catch (const rispa::ctl::UsageError& error) {
    std::fprintf(stderr, "rispactl %s: %s\n", cmd.c_str(), error.what());
  } catch (const std::system_error& error) {
    std::fprintf(stderr, "rispactl: %s (is rispad running, and may this user use %s?)\n", error.what(),
                 socket_path.c_str());
  } catch (const std::exception& error) {
    std::fprintf(stderr, "rispactl: %s\n", error.what());
  }
  return kUsageOrConnection;
}

}  // namespace

// Whatever escapes the command line's setup ends the program with its message (rather than
// std::terminate).
int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "rispactl: %s\n", error.what());
    return kUsageOrConnection;
  }
}
