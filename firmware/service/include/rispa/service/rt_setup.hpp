#pragma once
// Real-time set-up of the calling thread: SCHED_FIFO priority, CPU affinity, mlockall, stack
// prefault, thread name. Every call is checked and its outcome recorded in an RtReport; nothing
// here decides what a failure means: the daemon applies its policy (refuse or run degraded) to
// the report and shows it in status. Call before arming, after the allocations of set-up
// (MCL_FUTURE then also locks what is mapped later).

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace rispa::service {

struct RtStep {
  std::string name;  // "sched_fifo", "cpu_affinity", "mlockall", "prefault_stack", "thread_name"
  bool ok = false;
  int error_number = 0;  // errno of the failing call, 0 when ok
  std::string detail;    // what was asked ("priority 80", "cpus 2,3") and, on failure, strerror text
};

struct RtReport {
  std::vector<RtStep> steps;

  [[nodiscard]] bool all_ok() const noexcept;
  [[nodiscard]] std::vector<std::string> failures()
      const;                                     // "sched_fifo: priority 80: Operation not permitted"
  [[nodiscard]] std::string summary() const;     // one line for the log
  [[nodiscard]] nlohmann::json to_json() const;  // {"ok": bool, "steps": [{name, ok, errno, detail}]}
};

struct RtRequest {
  int fifo_priority = 0;    // 1..99; 0 leaves the scheduling policy alone
  std::vector<int> cpus;    // empty leaves the affinity alone
  bool lock_memory = true;  // mlockall(MCL_CURRENT | MCL_FUTURE)
  // 0 skips; must be well below the thread's stack size.
  std::size_t prefault_stack_bytes = std::size_t{256} * 1024;
  std::string thread_name;  // empty skips; at most 15 characters (kernel limit)
};

// Each applies to the calling thread (mlockall to the whole process) and never throws on a
// failed system call: the failure is in the returned step.
RtStep set_fifo_priority(int priority);
RtStep set_cpu_affinity(const std::vector<int>& cpus);
RtStep lock_all_memory();
RtStep prefault_stack(std::size_t bytes);
RtStep set_thread_name(const std::string& name);

// Runs the requested steps in order: name, affinity, priority, mlockall, prefault.
RtReport setup_realtime_thread(const RtRequest& request);

}  // namespace rispa::service
