#include "rispa/service/rt_readiness.hpp"

#include <sys/resource.h>
#include <sys/utsname.h>

#include <fstream>
#include <optional>
#include <sstream>

namespace rispa::service {
namespace {

constexpr std::size_t kMaxShownChars = 120;  // a value quoted from a file is cut here
constexpr unsigned kCapIpcLock = 14;
constexpr unsigned kCapSysNice = 23;

std::string shown(std::string text) {
  if (text.size() > kMaxShownChars) text = text.substr(0, kMaxShownChars) + "...";
  return text;
}

std::optional<std::string> first_line(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  if (!in || !std::getline(in, line)) return std::nullopt;
  return line;
}

// "Name:\tvalue" of /proc/self/status.
std::optional<std::string> status_field(const SystemView& system, const std::string& name) {
  std::ifstream in(system.proc_root / "self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(name + ":", 0) == 0) {
      const auto start = line.find_first_not_of(" \t", name.size() + 1);
      return start == std::string::npos ? std::string() : line.substr(start);
    }
  }
  return std::nullopt;
}

bool has_capability(const SystemView& system, unsigned bit) {
  const auto mask = status_field(system, "CapEff");
  if (!mask) return false;
  try {
    return ((std::stoull(*mask, nullptr, 16) >> bit) & 1U) != 0;
  } catch (const std::exception&) {
    return false;
  }
}

// A kernel CPU list ("0-2,5"); flags such as isolcpus' "domain," or "managed_irq," are skipped.
bool cpu_in_list(const std::string& list, int cpu) {
  std::stringstream items(list);
  std::string item;
  while (std::getline(items, item, ',')) {
    try {
      const auto dash = item.find('-');
      const int low = std::stoi(item.substr(0, dash));
      const int high = dash == std::string::npos ? low : std::stoi(item.substr(dash + 1));
      if (cpu >= low && cpu <= high) return true;
    } catch (const std::exception&) {
    }
  }
  return false;
}

// The value of `name=` on the kernel command line, empty when absent.
std::string cmdline_value(const SystemView& system, const std::string& name) {
  std::stringstream words(first_line(system.proc_root / "cmdline").value_or(""));
  std::string word;
  while (words >> word) {
    if (word.rfind(name + "=", 0) == 0) return word.substr(name.size() + 1);
  }
  return "";
}

ReadinessLine pass(std::string check, std::string finding) {
  return {std::move(check), Verdict::pass, std::move(finding), ""};
}
ReadinessLine warn(std::string check, std::string finding, std::string fix) {
  return {std::move(check), Verdict::warn, std::move(finding), std::move(fix)};
}
ReadinessLine fail(std::string check, std::string finding, std::string fix) {
  return {std::move(check), Verdict::fail, std::move(finding), std::move(fix)};
}

ReadinessLine check_preemption(const SystemView& system) {
  if (first_line(system.sys_root / "kernel/realtime").value_or("") == "1") {
    return pass("preemption", "PREEMPT_RT kernel (/sys/kernel/realtime = 1)");
  }
  if (system.kernel_version.find("PREEMPT_RT") != std::string::npos) {
    return pass("preemption", "PREEMPT_RT kernel (uname -v: " + shown(system.kernel_version) + ")");
  }
  return warn("preemption",
              "not a PREEMPT_RT kernel (uname -v: " + shown(system.kernel_version) +
                  "): worst-case wake-ups reach milliseconds under load",
              "install the real-time kernel (Debian: apt install linux-image-rt-arm64) and reboot into it");
}

ReadinessLine check_rt_throttling(const SystemView& system) {
  const auto runtime = first_line(system.proc_root / "sys/kernel/sched_rt_runtime_us");
  const auto period = first_line(system.proc_root / "sys/kernel/sched_rt_period_us");
  const char* fix = "sysctl -w kernel.sched_rt_runtime_us=950000 (persistent: /etc/sysctl.d/)";
  long long runtime_us = 0;
  long long period_us = 0;
  try {
    runtime_us = std::stoll(runtime.value_or(""));
    period_us = std::stoll(period.value_or("1000000"));
  } catch (const std::exception&) {
    return warn("rt_throttling", "cannot read /proc/sys/kernel/sched_rt_runtime_us", fix);
  }
  if (runtime_us < 0) return pass("rt_throttling", "off (sched_rt_runtime_us = -1)");
  if (runtime_us == 0)
    return fail("rt_throttling", "sched_rt_runtime_us = 0: SCHED_FIFO threads get no CPU time", fix);
  const std::string finding =
      std::to_string(runtime_us) + " of " + std::to_string(period_us) + " us per period";
  if (period_us > 0 && runtime_us * 2 < period_us) {
    return warn("rt_throttling", finding + ": real-time threads are stopped for most of each period", fix);
  }
  return pass("rt_throttling", finding);
}

ReadinessLine check_cpu_isolation(const SystemView& system, const RtTarget& target) {
  if (target.cpu < 0) {
    return warn(
        "cpu_isolation", "no CPU configured ([rt] cpu = -1): the control thread competes on every CPU",
        "set [rt] cpu (e.g. 3 on a 4-core board) and isolate it: isolcpus=3 nohz_full=3 rcu_nocbs=3 on the "
        "kernel command line (/boot/firmware/cmdline.txt on a Raspberry Pi)");
  }
  const std::string cpu = std::to_string(target.cpu);
  const auto allowed = status_field(system, "Cpus_allowed_list");
  if (allowed && !cpu_in_list(*allowed, target.cpu)) {
    return fail("cpu_isolation",
                "cpu " + cpu + " is outside this process's cpuset (allowed: " + shown(*allowed) + ")",
                "choose [rt] cpu among the allowed CPUs, or widen the cpuset (the unit's AllowedCPUs=)");
  }
  const bool isolated =
      cpu_in_list(first_line(system.sys_root / "devices/system/cpu/isolated").value_or(""), target.cpu) ||
      cpu_in_list(cmdline_value(system, "isolcpus"), target.cpu);
  const bool tickless = cpu_in_list(cmdline_value(system, "nohz_full"), target.cpu);
  const std::string fix =
      "isolcpus=" + cpu + " nohz_full=" + cpu + " rcu_nocbs=" + cpu + " on the kernel command line";
  if (!isolated)
    return warn("cpu_isolation", "cpu " + cpu + " is not isolated: other tasks are scheduled on it", fix);
  if (!tickless) return pass("cpu_isolation", "cpu " + cpu + " isolated (isolcpus), not nohz_full");
  return pass("cpu_isolation", "cpu " + cpu + " isolated (isolcpus, nohz_full)");
}

ReadinessLine check_governor(const SystemView& system, const RtTarget& target) {
  const std::string cpu = std::to_string(target.cpu < 0 ? 0 : target.cpu);
  const auto governor =
      first_line(system.sys_root / ("devices/system/cpu/cpu" + cpu + "/cpufreq/scaling_governor"));
  if (!governor) return pass("cpu_governor", "no cpufreq on cpu " + cpu + " (fixed clock)");
  if (*governor == "performance") return pass("cpu_governor", "performance on cpu " + cpu);
  return warn("cpu_governor",
              "governor '" + shown(*governor) + "' on cpu " + cpu + ": clock changes add wake-up latency",
              "echo performance | tee /sys/devices/system/cpu/cpu*/cpufreq/scaling_governor (persistent: "
              "cpufrequtils' GOVERNOR=performance)");
}

// Limits are this process's: run the check as the service runs (systemd-run -p LimitRTPRIO=90 ...) to see
// its.
ReadinessLine check_rtprio(const SystemView& system, const RtTarget& target) {
  if (has_capability(system, kCapSysNice)) return pass("rlimit_rtprio", "CAP_SYS_NICE: any priority");
  const std::string finding = "RLIMIT_RTPRIO " + std::to_string(system.rtprio_limit);
  if (system.rtprio_limit >= static_cast<std::uint64_t>(target.priority)) {
    return pass("rlimit_rtprio", finding + " >= [rt] priority " + std::to_string(target.priority));
  }
  return fail(
      "rlimit_rtprio",
      finding + " < [rt] priority " + std::to_string(target.priority) + ": SCHED_FIFO is refused (EPERM)",
      "LimitRTPRIO= in the unit (the shipped rispad.service sets 90); for a shell, "
      "'rispa - rtprio 90' in /etc/security/limits.d/rispa.conf");
}

ReadinessLine check_memlock(const SystemView& system) {
  if (has_capability(system, kCapIpcLock)) return pass("rlimit_memlock", "CAP_IPC_LOCK: no limit");
  if (system.memlock_limit_bytes == SystemView::kUnlimited)
    return pass("rlimit_memlock", "RLIMIT_MEMLOCK unlimited");
  const std::string finding = "RLIMIT_MEMLOCK " + std::to_string(system.memlock_limit_bytes >> 10) + " KiB";
  const char* fix =
      "LimitMEMLOCK=infinity in the unit (the shipped rispad.service sets it); for a shell, "
      "'rispa - memlock unlimited' in /etc/security/limits.d/rispa.conf";
  if (system.memlock_limit_bytes < kMemlockNeededBytes) {
    return fail("rlimit_memlock", finding + " < 64 MiB: mlockall leaves rispad unable to allocate", fix);
  }
  return warn("rlimit_memlock", finding + ": once locked, allocations beyond it fail", fix);
}

// CONFIG_RT_GROUP_SCHED gives every cgroup its own real-time budget, 0 by default for the ones systemd makes:
// SCHED_FIFO then fails with EPERM inside a service's cgroup although the limits allow it (LinuxCNC's known
// issue with Raspberry Pi kernels). The budget is cpu.rt_runtime_us of the process's cpu cgroup.
ReadinessLine check_rt_group_budget(const SystemView& system) {
  std::ifstream in(system.proc_root / "self/cgroup");
  std::string line;
  while (std::getline(in, line)) {
    const auto first = line.find(':');
    const auto second = line.find(':', first + 1);
    if (first == std::string::npos || second == std::string::npos) continue;
    const std::string controllers = line.substr(first + 1, second - first - 1);
    const std::string path = line.substr(second + 1);
    std::stringstream names(controllers);
    std::string name;
    bool cpu_hierarchy = controllers.empty();  // cgroup v2: one hierarchy for every controller
    while (std::getline(names, name, ',')) cpu_hierarchy = cpu_hierarchy || name == "cpu";
    if (!cpu_hierarchy) continue;
    const auto directory =
        system.sys_root / "fs/cgroup" / controllers / std::filesystem::path(path).relative_path();
    const auto budget = first_line(directory / "cpu.rt_runtime_us");
    if (!budget) continue;
    if (budget == "0" && path != "/") {
      return fail(
          "rt_group_budget",
          "cgroup " + shown(path) +
              " has cpu.rt_runtime_us = 0 (RT_GROUP_SCHED): SCHED_FIFO fails with EPERM",
          "give the cgroup and each parent a budget (echo 950000 > .../cpu.rt_runtime_us, parents first), "
          "or use a kernel without CONFIG_RT_GROUP_SCHED (Debian's)");
    }
    return pass("rt_group_budget", "cgroup " + shown(path) + ": cpu.rt_runtime_us = " + shown(*budget));
  }
  return pass("rt_group_budget",
              "no real-time group budget applies (no cpu.rt_runtime_us: RT_GROUP_SCHED off)");
}

}  // namespace

const char* to_string(Verdict verdict) noexcept {
  switch (verdict) {
    case Verdict::pass:
      return "pass";
    case Verdict::warn:
      return "warn";
    case Verdict::fail:
      return "fail";
  }
  return "fail";
}

SystemView live_system() {
  SystemView system;
  utsname names{};
  if (::uname(&names) == 0) system.kernel_version = names.version;
  rlimit limit{};
  if (::getrlimit(RLIMIT_RTPRIO, &limit) == 0) system.rtprio_limit = limit.rlim_cur;
  if (::getrlimit(RLIMIT_MEMLOCK, &limit) == 0) {
    system.memlock_limit_bytes = limit.rlim_cur == RLIM_INFINITY ? SystemView::kUnlimited : limit.rlim_cur;
  }
  return system;
}

std::vector<ReadinessLine> check_rt_readiness(const SystemView& system, const RtTarget& target) {
  return {check_preemption(system),       check_rt_throttling(system),  check_cpu_isolation(system, target),
          check_governor(system, target), check_rtprio(system, target), check_memlock(system),
          check_rt_group_budget(system)};
}

Verdict worst(const std::vector<ReadinessLine>& lines) noexcept {
  Verdict result = Verdict::pass;
  for (const auto& line : lines) {
    if (line.verdict == Verdict::fail) return Verdict::fail;
    if (line.verdict == Verdict::warn) result = Verdict::warn;
  }
  return result;
}

std::string format_line(const ReadinessLine& line) {
  std::string text = std::string(to_string(line.verdict)) + "  " + line.check + ": " + line.finding;
  if (!line.fix.empty()) text += "\n      fix: " + line.fix;
  return text;
}

nlohmann::json to_json(const std::vector<ReadinessLine>& lines) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& line : lines) {
    list.push_back({{"check", line.check},
                    {"verdict", to_string(line.verdict)},
                    {"finding", line.finding},
                    {"fix", line.fix}});
  }
  return {{"verdict", to_string(worst(lines))}, {"checks", list}};
}

}  // namespace rispa::service
