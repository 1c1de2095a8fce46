#pragma once
// `rispad --check-rt[=SECONDS]`: the machine's real-time readiness (rispa/service/rt_readiness.hpp) for the
// configured [rt] section, then the wake-up latency of a thread set up as the control thread is, at the
// loop's period, with cyclictest's side by side when installed (rispa/service/latency_probe.hpp).

#include <cstdint>
#include <iosfwd>

#include "rispa/daemon/daemon_config.hpp"
#include "rispa/service/rt_readiness.hpp"
#include "rispa/service/rt_setup.hpp"

namespace rispa::daemon {

// What the control thread asks for ([rt] priority, cpu, lock_memory, prefault_stack_kib; named rispad-rt).
[[nodiscard]] service::RtRequest rt_request(const RtConfig& rt);
[[nodiscard]] service::RtTarget rt_target(const RtConfig& rt);

// Prints one line per check (pass / warn / fail with the fix), the histogram and the figures; measures for
// `seconds` (0: the static checks only). Returns kExitOk when no line failed, kExitFault otherwise.
int check_rt(const service::SystemView& system, const RtConfig& rt, std::int64_t period_ns, double seconds,
             std::ostream& out);

}  // namespace rispa::daemon
