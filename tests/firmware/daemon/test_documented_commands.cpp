// Every command README.md and firmware/rispad/README.md show is run, so the documentation cannot drift (issue
// 14): the commands are taken from the Markdown itself (code spans and lines of fenced blocks that start with
// `rispactl ` or `rispad `), expanded (`a | b | c` and `start|check` are alternatives, `[...]` optional
// parts: each alternative, with and without the optional parts), their placeholders given values (FILE after
// each option, S, JSON, PATH, `z_mm=...`, FAULT, N, /path/wave.csv, SECTION.KEY=VALUE, SECONDS, the installed
// /etc/rispa/rispa.toml), and run as the operator would type them (through sh): rispactl against one rispad
// on the simulated rig, each rispad invocation on its own (virtual time, 1 s, unless it says otherwise;
// --check-rt measures 1 s). Each must exit 0 (--check-rt: 0 or 1, its verdict on this machine, with the
// report printed). A code span that is the beginning of another documented command (`rispactl mark` beside
// `rispactl mark "text"`) is a mention, not a command of its own.

// GCC 12 warns of a maybe-uninitialized std::function inside std::regex's compiler under -O2 with the
// sanitizers (GCC bug 105562, a false positive in libstdc++'s own code): not this file's to fix.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include <sys/wait.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "process.hpp"
#include "rispad_instance.hpp"
#include "sim_config.hpp"

using namespace std::chrono_literals;

namespace {

const std::string kSource = RISPA_SOURCE_DIR;
using rispa::testing::kSimConfig;
const std::string kProtocol = kSource + "/config/protocols/healthy_then_pathological.toml";

std::string collapse_spaces(const std::string& text) {
  std::string out;
  for (const char c : text) {
    const bool space = c == ' ' || c == '\n' || c == '\t';
    if (space && (out.empty() || out.back() == ' ')) continue;
    out.push_back(space ? ' ' : c);
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

bool is_command(const std::string& text) {
  return text.starts_with("rispactl ") || text.starts_with("rispad ");
}

// The commands a Markdown file shows: code spans (which may wrap a line) and fenced lines.
std::vector<std::string> commands_in(const std::string& markdown) {
  std::vector<std::string> found;
  bool fenced = false;
  std::string prose;
  std::istringstream lines(markdown);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.starts_with("```")) {
      fenced = !fenced;
      continue;
    }
    if (fenced) {
      const std::string text = collapse_spaces(line);
      if (is_command(text)) found.push_back(text);
    } else {
      prose += line + '\n';
    }
  }
  for (std::size_t open = prose.find('`'); open != std::string::npos; open = prose.find('`', open + 1)) {
    const std::size_t close = prose.find('`', open + 1);
    if (close == std::string::npos) break;
    const std::string text = collapse_spaces(prose.substr(open + 1, close - open - 1));
    if (is_command(text)) found.push_back(text);
    open = close;
  }
  return found;
}

std::vector<std::string> split(const std::string& text, const std::string& separator) {
  std::vector<std::string> parts;
  std::size_t from = 0;
  for (std::size_t at = text.find(separator); at != std::string::npos; at = text.find(separator, from)) {
    parts.push_back(text.substr(from, at - from));
    from = at + separator.size();
  }
  parts.push_back(text.substr(from));
  return parts;
}

// `rispactl status | stats | arm`: the later alternatives replace the first one's last word.
std::vector<std::string> expand_word_alternatives(const std::string& command) {
  const std::vector<std::string> parts = split(command, " | ");
  if (parts.size() == 1 || command.find('[') != std::string::npos) return {command};
  const std::string stem = parts.front().substr(0, parts.front().rfind(' ') + 1);
  std::vector<std::string> out{parts.front()};
  for (std::size_t i = 1; i < parts.size(); ++i) out.push_back(stem + parts[i]);
  return out;
}

// `start|check FILE`: one command per alternative of the (first) word holding a '|'.
std::vector<std::string> expand_inline_alternatives(const std::string& command) {
  const std::regex word(R"((^|\s)([A-Za-z_]+(\|[A-Za-z_]+)+)(\s|$))");
  std::smatch m;
  if (!std::regex_search(command, m, word)) return {command};
  std::vector<std::string> out;
  for (const std::string& alternative : split(m[2].str(), "|")) {
    const std::string one = command.substr(0, static_cast<std::size_t>(m.position(2))) + alternative +
                            command.substr(static_cast<std::size_t>(m.position(2) + m.length(2)));
    for (const std::string& more : expand_inline_alternatives(one)) out.push_back(more);
  }
  return out;
}

// `[--program JSON | --protocol FILE]` and the like: without any optional part, and with all of them (one
// alternative of each at a time).
std::vector<std::string> expand_optional(const std::string& command) {
  const std::regex group(R"(\s*\[([^\]]*)\])");
  const std::string bare = std::regex_replace(command, group, "");
  std::vector<std::string> full{command};
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<std::string> next;
    for (const std::string& c : full) {
      std::smatch m;
      if (!std::regex_search(c, m, group)) {
        next.push_back(c);
        continue;
      }
      changed = true;
      for (const std::string& alternative : split(m[1].str(), " | ")) {
        next.push_back(m.prefix().str() + " " + alternative + m.suffix().str());
      }
    }
    full = next;
  }
  std::vector<std::string> out{bare};
  for (const std::string& c : full) {
    if (c != bare) out.push_back(c);
  }
  return out;
}

struct Values {
  std::string socket, telemetry, trajectory, calibration;
};

// The placeholders' values: FILE by the option or word before it.
std::string substitute(std::string command, const Values& v) {
  const std::pair<const char*, std::string> replacements[] = {
      {"--set SECTION.KEY=VALUE ...", "--set controller.mode=sdre"},
      {"--check-rt =SECONDS", "--check-rt=1"},  // `--check-rt[=SECONDS]` with its optional part
      {"/etc/rispa/rispa.toml",
       kSource + "/config/rispa.toml"},  // the bring-up guide's installed configuration
      {"--config FILE", "--config " + kSimConfig},
      {"--check-config FILE", "--check-config " + kSimConfig},
      {"--protocol FILE", "--protocol " + kProtocol},
      {"--telemetry FILE", "--telemetry " + v.telemetry},
      {"protocol start FILE", "protocol start " + kProtocol},
      {"protocol check FILE", "protocol check " + kProtocol},
      {"--duration S", "--duration 1"},
      {"--program JSON", R"(--program '{"type":"peristalsis","frequency_hz":0.5,"amplitude_mm":15}')"},
      {"--socket PATH", "--socket " + v.socket},
      {"file=/path/wave.csv", "file=" + v.trajectory},
      {"z_mm=...", "z_mm=15"},
      {"inject FAULT", "inject sensor_saturated"},  // a per-HCS fault (hcs=N applies), tripping at once
      {"hcs=N", "hcs=1"},
      {"at_s=T", "at_s=100000"},  // scheduled beyond any documented run: it never lands
      {"--output FILE", "--output " + v.calibration},
      {"--json FILE", "--json " + v.calibration + ".json"},
      {"--record FILE", "--record " + v.calibration + ".csv"},
      {"--hcs N", "--hcs 1"},
  };
  for (const auto& [from, to] : replacements) {
    for (std::size_t at = command.find(from); at != std::string::npos;
         at = command.find(from, at + to.size())) {
      command.replace(at, std::string(from).size(), to);
    }
  }
  return command;
}

// Documented commands, expanded, placeholders filled in (rispactl's own socket option not yet).
std::vector<std::string> documented_commands(const Values& values) {
  std::vector<std::string> raw;
  for (const char* file : {"/README.md", "/firmware/rispad/README.md"}) {
    for (const std::string& c : commands_in(rispa::testing::read_file(kSource + file))) raw.push_back(c);
  }
  std::vector<std::string> expanded;
  for (const std::string& c : raw) {
    for (const std::string& a : expand_word_alternatives(c)) {
      for (const std::string& b : expand_inline_alternatives(a)) {
        for (const std::string& d : expand_optional(b)) expanded.push_back(d);
      }
    }
  }
  std::vector<std::string> out;
  for (const std::string& c : expanded) {
    const bool mention = std::any_of(expanded.begin(), expanded.end(), [&](const std::string& other) {
      return other.size() > c.size() && other.starts_with(c + " ");
    });
    const std::string command = substitute(c, values);
    if (!mention && std::find(out.begin(), out.end(), command) == out.end()) out.push_back(command);
  }
  return out;
}

// The words after `rispactl` (its own options skipped): what state the command needs.
std::string subcommand(const std::string& command) {
  std::istringstream words(command.substr(std::string("rispactl ").size()));
  std::string word, out;
  while (words >> word) {
    if (word == "--socket" || word == "--timeout-ms") {
      words >> word;
      continue;
    }
    out = word;
    if (word == "protocol" && words >> word) out += " " + word;
    break;
  }
  return out;
}

struct Shell {
  int code = -1;
  std::string output;
};

Shell shell(const std::string& command, const std::string& output_path) {
  const int status = std::system((command + " > " + output_path + " 2>&1").c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, rispa::testing::read_file(output_path)};
}

// rispactl with the test daemon's socket; rispad in virtual time for 1 s on its own socket unless it says
// otherwise.
std::string with_binaries(const std::string& command, const std::string& socket, const Values& values) {
  if (command.starts_with("rispad ")) {
    std::string line = RISPAD_PATH + command.substr(6);
    if (command.find("--check-config") != std::string::npos) return line;
    // The readiness report measures 1 s instead of its default 30 (as a run lasts 1 s instead of forever).
    if (const auto at = line.find("--check-rt"); at != std::string::npos) {
      if (line.compare(at, 11, "--check-rt=") != 0) line.insert(at + 10, "=1");
      return line;
    }
    if (command.find("--virtual-time") == std::string::npos) line += " --virtual-time";
    if (command.find("--duration") == std::string::npos) line += " --duration 1";
    if (command.find("--socket") == std::string::npos) line += " --socket " + values.socket;
    return line;
  }
  std::string rest = command.substr(8);
  const std::regex socket_option(R"(--socket\s+("[^"]*"|\S+))");
  if (std::regex_search(rest, socket_option)) {
    rest = std::regex_replace(rest, socket_option, "--socket " + socket);
  } else {
    rest = " --socket " + socket + rest;
  }
  return RISPACTL_PATH + rest;
}

}  // namespace

TEST_CASE("documentation: the commands are found and expanded", "[daemon][docs]") {
  const Values values{"S", "T", "W", "C"};
  const std::vector<std::string> commands = documented_commands(values);
  const std::set<std::string> subcommands = [&] {
    std::set<std::string> s;
    for (const std::string& c : commands) {
      if (c.starts_with("rispactl ")) s.insert(subcommand(c));
    }
    return s;
  }();
  for (const char* expected : {"status", "stats", "arm", "disarm", "stop", "reset", "program", "stream",
                               "protocol start", "protocol check", "protocol pause", "protocol resume",
                               "protocol skip", "protocol abort", "mark", "inject"}) {
    INFO(expected);
    CHECK(subcommands.count(expected) == 1);
  }
  CHECK(std::count(commands.begin(), commands.end(), "rispactl program regulation target_mm=15 time_s=3") ==
        1);
  CHECK(std::count_if(commands.begin(), commands.end(),
                      [](const std::string& c) { return c.starts_with("rispad "); }) >= 4);
  for (const std::string& c : commands) {
    INFO(c);
    CHECK(c.find("FILE") == std::string::npos);
    CHECK(c.find("...") == std::string::npos);
    CHECK(c.find('[') == std::string::npos);
    CHECK(c.find(" | ") == std::string::npos);
  }
}

TEST_CASE("documentation: every command README.md and firmware/rispad/README.md show runs against rispad",
          "[daemon][docs][e2e]") {
  rispa::testing::ScratchDir scratch;
  const std::string trajectory = scratch.file("wave.csv");
  {
    std::ofstream csv(trajectory);
    csv << "t,z1,z2,z3,z4,z5\n";
    for (int k = 0; k <= 100; ++k) csv << k * 0.02 << ",5,5,5,5,5\n";
  }
  // Real time for the daemon the rispactl commands talk to: in virtual time the example protocol's 160 s pass
  // between two commands, so there would be no protocol left to pause.
  rispa::testing::RispadInstance rispad(scratch, "docs");
  const std::string socket = rispad.socket();
  REQUIRE(rispad.wait_state("running")["state"] == "running");
  const Values values{scratch.file("own.sock"), scratch.file("own.csv"), trajectory,
                      scratch.file("calibration.toml")};

  // What each rispactl subcommand needs first (its results are not checked; a command is run from that
  // state).
  const std::vector<std::string> to_running = {"protocol abort", "inject clear", "reset", "arm"};
  const auto with = [&](std::vector<std::string> steps, const std::vector<std::string>& more) {
    steps.insert(steps.end(), more.begin(), more.end());
    return steps;
  };
  const std::map<std::string, std::vector<std::string>> before = {
      {"status", {}},
      {"stats", {}},
      {"mark", {}},
      {"watch", {}},
      {"program", to_running},
      {"stream", to_running},
      {"arm", {"protocol abort", "inject clear", "reset", "disarm"}},
      {"disarm", to_running},
      {"stop", to_running},
      {"reset", {"protocol abort", "inject estop", "inject clear"}},
      {"inject", {"inject clear", "reset"}},
      {"calibrate", {"protocol abort", "inject clear", "reset", "disarm"}},
      {"identify", {"protocol abort", "inject clear", "reset", "disarm"}},
      {"reload-model", {"protocol abort", "inject clear", "reset", "disarm"}},
      {"protocol check", {}},
      {"protocol start", to_running},
      {"protocol pause", with(to_running, {"protocol start " + kProtocol})},
      {"protocol resume", with(to_running, {"protocol start " + kProtocol, "protocol pause"})},
      {"protocol skip", with(to_running, {"protocol start " + kProtocol})},
      {"protocol abort", with(to_running, {"protocol start " + kProtocol})},
  };
  // A sensor cleared of an injected fault recovers for [[sensor]] recovery_periods first (a sensor_bus fault
  // meanwhile, and reset is refused while it persists): reset until the daemon leaves the safe state.
  // A fresh connection each time: the instance's own one has been idle longer than [socket] idle_timeout_s
  // when the commands above run slowly (sanitizers), and rispad has closed it.
  const auto state = [&] {
    return rispa::service::CommandClient(socket).request({{"cmd", "status"}}).value("state", "");
  };
  const auto reset_until_not_safe = [&] {
    for (int attempt = 0; attempt < 50 && state() == "safe"; ++attempt) {
      (void)shell(std::string(RISPACTL_PATH) + " --socket " + socket + " reset", scratch.file("cleanup"));
      std::this_thread::sleep_for(100ms);
    }
  };
  // A protocol accepted by `protocol start` is "waiting" until the control thread starts its first phase (a
  // plan build later: seconds under the sanitizers), and pause, skip and resume need it running.
  const auto wait_protocol_running = [&] {
    for (int attempt = 0; attempt < 200; ++attempt) {
      const nlohmann::json reply = rispa::service::CommandClient(socket).request({{"cmd", "status"}});
      if (reply.contains("protocol") && reply["protocol"].is_object() &&
          reply["protocol"].value("stage", "") == "running")
        return;
      std::this_thread::sleep_for(50ms);
    }
  };
  int number = 0;
  for (const std::string& command : documented_commands(values)) {
    const std::string out = scratch.file("command" + std::to_string(++number));
    if (command.starts_with("rispactl ")) {
      const auto setup = before.find(subcommand(command));
      INFO(command << ": no state set up for '" << subcommand(command) << "' in this test");
      REQUIRE(setup != before.end());
      for (const std::string& step : setup->second) {
        (void)shell(std::string(RISPACTL_PATH) + " --socket " + socket + " " + step, out);
        std::this_thread::sleep_for(50ms);  // a fault injected trips at the next period
        if (step.starts_with("protocol start")) wait_protocol_running();
      }
      // A calibration or identification runs only while idle and healthy: out of an injected fault's
      // recovery first.
      if (setup->first == "calibrate" || setup->first == "identify") {
        reset_until_not_safe();
        (void)shell(std::string(RISPACTL_PATH) + " --socket " + socket + " disarm", out);
      }
    }
    const Shell result = shell(with_binaries(command, socket, values), out);
    INFO(command << " -> exit " << result.code << ": " << result.output.substr(0, 400));
    if (command.find("--check-rt") != std::string::npos) {
      // Its exit status reports this machine (1: a line fails here, e.g. the board's [rt] cpu 3 on a 2-core
      // machine), not whether the command works: that is the verdict line after the report.
      CHECK((result.code == 0 || result.code == 1));
      CHECK(result.output.find("\nrispad --check-rt: ") != std::string::npos);
    } else {
      CHECK(result.code == 0);
    }
  }
  for (const char* step : {"protocol abort", "inject clear"}) {
    (void)shell(std::string(RISPACTL_PATH) + " --socket " + socket + " " + step, scratch.file("cleanup"));
    std::this_thread::sleep_for(50ms);
  }
  reset_until_not_safe();
  rispad.process().signal(SIGTERM);
  const int code = rispad.process().wait_for(10000ms);
  INFO("the daemon's log: " << rispa::testing::read_file(scratch.file("docs.err")).substr(0, 3000));
  CHECK(code == 0);
}
