#include "rispa/service/rt_setup.hpp"

#include <alloca.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace rispa::service {
namespace {

RtStep outcome(std::string name, std::string detail, int error_number) {
  RtStep step{std::move(name), error_number == 0, error_number, std::move(detail)};
  if (error_number != 0) step.detail += std::string(": ") + std::strerror(error_number);
  return step;
}

std::string join_cpus(const std::vector<int>& cpus) {
  std::string text;
  for (const int cpu : cpus) text += (text.empty() ? "" : ",") + std::to_string(cpu);
  return text;
}

}  // namespace

RtStep set_fifo_priority(int priority) {
  sched_param param{};
  param.sched_priority = priority;
  // pthread_* return the error instead of setting errno.
  const int error = ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &param);
  return outcome("sched_fifo", "priority " + std::to_string(priority), error);
}

RtStep set_cpu_affinity(const std::vector<int>& cpus) {
  cpu_set_t set;
  CPU_ZERO(&set);
  for (const int cpu : cpus) {
    if (cpu < 0 || cpu >= CPU_SETSIZE) return outcome("cpu_affinity", "cpus " + join_cpus(cpus), EINVAL);
    CPU_SET(static_cast<std::size_t>(cpu), &set);
  }
  const int error = ::pthread_setaffinity_np(::pthread_self(), sizeof(set), &set);
  return outcome("cpu_affinity", "cpus " + join_cpus(cpus), error);
}

RtStep lock_all_memory() {
  const int error = ::mlockall(MCL_CURRENT | MCL_FUTURE) == 0 ? 0 : errno;
  return outcome("mlockall", "MCL_CURRENT|MCL_FUTURE", error);
}

// Touches `bytes` of stack below the caller once, so later page faults on the control thread's
// stack (milliseconds each on an SD card system) happen now; mlockall keeps the pages resident.
RtStep prefault_stack(std::size_t bytes) {
  auto* stack = static_cast<volatile unsigned char*>(alloca(bytes));
  const auto page_bytes = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
  for (std::size_t offset = 0; offset < bytes; offset += page_bytes) stack[offset] = 0;
  return outcome("prefault_stack", std::to_string(bytes / 1024) + " KiB", 0);
}

RtStep set_thread_name(const std::string& name) {
  const int error = ::pthread_setname_np(::pthread_self(), name.c_str());
  return outcome("thread_name", name, error);
}

RtReport setup_realtime_thread(const RtRequest& request) {
  RtReport report;
  if (!request.thread_name.empty()) report.steps.push_back(set_thread_name(request.thread_name));
  if (!request.cpus.empty()) report.steps.push_back(set_cpu_affinity(request.cpus));
  if (request.fifo_priority != 0) report.steps.push_back(set_fifo_priority(request.fifo_priority));
  if (request.lock_memory) report.steps.push_back(lock_all_memory());
  if (request.prefault_stack_bytes > 0) report.steps.push_back(prefault_stack(request.prefault_stack_bytes));
  return report;
}

bool RtReport::all_ok() const noexcept {
  return std::ranges::all_of(steps, [](const RtStep& step) { return step.ok; });
}

std::vector<std::string> RtReport::failures() const {
  std::vector<std::string> out;
  for (const auto& step : steps) {
    if (!step.ok) out.push_back(step.name + ": " + step.detail);
  }
  return out;
}

std::string RtReport::summary() const {
  std::string text = all_ok() ? "real-time set-up ok:" : "real-time set-up DEGRADED:";
  for (const auto& step : steps) text += " " + step.name + (step.ok ? "=ok" : "=FAILED(" + step.detail + ")");
  return text;
}

nlohmann::json RtReport::to_json() const {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& step : steps) {
    list.push_back(
        {{"name", step.name}, {"ok", step.ok}, {"errno", step.error_number}, {"detail", step.detail}});
  }
  return {{"ok", all_ok()}, {"steps", list}};
}

}  // namespace rispa::service
