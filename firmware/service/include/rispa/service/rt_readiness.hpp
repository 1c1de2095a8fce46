#pragma once
// Real-time readiness of the machine rispad runs on (`rispad --check-rt`, status `rt.readiness`): each
// line is pass, warn or fail with what was found and the fix. Read from /proc and /sys below injectable
// roots (tests use fake trees), the kernel's version string and the process's resource limits, never
// from the control thread. Thresholds are for the 50 Hz loop (firmware/rispad/README.md "Real time").

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace rispa::service {

enum class Verdict { pass, warn, fail };
[[nodiscard]] const char* to_string(Verdict verdict) noexcept;

struct ReadinessLine {
  std::string check;  // "preemption", "rt_throttling", "cpu_isolation", "cpu_governor", "rlimit_rtprio", ...
  Verdict verdict = Verdict::pass;
  std::string finding;  // what the machine has
  std::string fix;      // empty on pass
};

// What the checks read. live_system() fills it from this process; tests point the roots at fake trees.
struct SystemView {
  std::filesystem::path proc_root = "/proc";
  std::filesystem::path sys_root = "/sys";
  std::string kernel_version;             // uname -v, e.g. "#1 SMP PREEMPT_RT Debian 6.1.0-rt"
  std::uint64_t rtprio_limit = 0;         // RLIMIT_RTPRIO soft limit
  std::uint64_t memlock_limit_bytes = 0;  // RLIMIT_MEMLOCK soft limit, kUnlimited for infinity
  static constexpr std::uint64_t kUnlimited = UINT64_MAX;
};
[[nodiscard]] SystemView live_system();

struct RtTarget {
  int priority = 80;  // [rt] priority
  int cpu = -1;       // [rt] cpu, -1 = no affinity
};

// The memory rispad locks (peak resident size 23 MiB, firmware/rispad/README.md) with room to spare.
inline constexpr std::uint64_t kMemlockNeededBytes = std::uint64_t{64} << 20;

[[nodiscard]] std::vector<ReadinessLine> check_rt_readiness(const SystemView& system, const RtTarget& target);

[[nodiscard]] Verdict worst(const std::vector<ReadinessLine>& lines) noexcept;
[[nodiscard]] std::string format_line(const ReadinessLine& line);  // "warn  preemption: ... -> fix: ..."
[[nodiscard]] nlohmann::json to_json(const std::vector<ReadinessLine>& lines);

}  // namespace rispa::service
