#include "rispa/daemon/check_rt.hpp"

#include <future>
#include <ostream>
#include <string>

#include "rispa/daemon/daemon.hpp"
#include "rispa/service/latency_probe.hpp"

namespace rispa::daemon {

service::RtRequest rt_request(const RtConfig& rt) {
  service::RtRequest request;
  request.fifo_priority = rt.priority;
  if (rt.cpu >= 0) request.cpus = {rt.cpu};
  request.lock_memory = rt.lock_memory;
  request.prefault_stack_bytes = static_cast<std::size_t>(rt.prefault_stack_bytes);
  request.thread_name = "rispad-rt";
  return request;
}

service::RtTarget rt_target(const RtConfig& rt) { return {rt.priority, rt.cpu}; }

int check_rt(const service::SystemView& system, const RtConfig& rt, std::int64_t period_ns, double seconds,
             std::ostream& out) {
  auto lines = service::check_rt_readiness(system, rt_target(rt));
  if (seconds > 0) {
    out << "rispad --check-rt: measuring wake-up latency for " << seconds << " s at " << period_ns / 1000
        << " us (rispad's clock and, side by side, cyclictest) ...\n"
        << std::flush;
    std::string why;
    auto reference = std::async(std::launch::async, [&] {
      return service::run_cyclictest(seconds, period_ns, rt.priority, rt.cpu, why);
    });
    const auto own = service::measure_own_latency(seconds, period_ns, rt_request(rt));
    const auto cyclictest = reference.get();
    lines.push_back(service::judge_latency(own, seconds));
    out << "wake-up latency histogram (rispad's clock; " << own.rt_setup.summary() << "):\n"
        << service::histogram_text(own.snapshot.latency);
    out << "  rispad:     " << service::figures_text(own.figures) << '\n';
    out << "  cyclictest: " << (cyclictest ? service::figures_text(*cyclictest) : why) << '\n';
  }
  for (const auto& line : lines) out << service::format_line(line) << '\n';
  const auto verdict = service::worst(lines);
  out << "rispad --check-rt: " << service::to_string(verdict)
      << (verdict == service::Verdict::pass ? "" : " (fix the lines above)") << '\n';
  return verdict == service::Verdict::fail ? kExitFault : kExitOk;
}

}  // namespace rispa::daemon
