#pragma once
// The wake-up latency part of `rispad --check-rt`: the daemon's own clock (RealClock, TimingStats) on a
// thread set up as the control thread is (SCHED_FIFO priority, affinity, mlockall), at the loop's period,
// for a given time; and the same measurement by cyclictest (rt-tests) side by side when it is installed.
//
// Thresholds for the 50 Hz loop (20 ms period; the cycle's own work is the sensor reads, 1.7 ms at
// 400 kHz I2C, plus a few µs of compute, see the README's bus budget):
//   pass  p99 <= 100 µs and max <= 500 µs   what a PREEMPT_RT board gives; the loop is never near its
//   deadline warn  max <= 5 ms                       the loop stays on time, but one more such stall costs
//   margin fail  max > 5 ms, or no sample          periods run late or are skipped (missed_periods, overruns)

#include <cstdint>
#include <optional>
#include <string>

#include "rispa/service/rt_readiness.hpp"
#include "rispa/service/rt_setup.hpp"
#include "rispa/service/timing_stats.hpp"

namespace rispa::service {

inline constexpr double kLatencyPassP99Us = 100.0;
inline constexpr double kLatencyPassMaxUs = 500.0;
inline constexpr double kLatencyWarnMaxUs = 5000.0;

struct LatencyFigures {
  std::uint64_t samples = 0;
  double min_us = 0, p50_us = 0, p99_us = 0, max_us = 0;
};

struct OwnLatency {
  LatencyFigures figures;
  TimingSnapshot snapshot;  // the histogram
  RtReport rt_setup;        // what the measuring thread got (SCHED_FIFO refused: measured at normal priority)
};

// Blocks for `seconds` (> 0) on its own thread, one wake-up per period.
[[nodiscard]] OwnLatency measure_own_latency(double seconds, std::int64_t period_ns,
                                             const RtRequest& request);

[[nodiscard]] LatencyFigures figures_of(const HistogramSnapshot<kLatencyBins>& latency);

// cyclictest -m -q -t 1 -p PRIORITY -i PERIOD -l LOOPS -h 20000 [-a CPU]; nullopt with `why` when it is
// not installed or printed no histogram.
[[nodiscard]] std::optional<LatencyFigures> run_cyclictest(double seconds, std::int64_t period_ns,
                                                           int priority, int cpu, std::string& why);
// Its -h output: "<µs> <count>" lines, then "# Min Latencies: ...", "# Max Latencies: ...".
[[nodiscard]] std::optional<LatencyFigures> parse_cyclictest_histogram(const std::string& text);

// The "wakeup_latency" line from the daemon's own figures, by the thresholds above.
[[nodiscard]] ReadinessLine judge_latency(const OwnLatency& own, double seconds);

// Rows "  < 50 us  1234  ####" over the histogram (bins to 1 ms, then the overflow and the maximum).
[[nodiscard]] std::string histogram_text(const HistogramSnapshot<kLatencyBins>& latency);
[[nodiscard]] std::string figures_text(
    const LatencyFigures& figures);  // "n 1500: min 13 / p50 49 / p99 663 / max 11303 us"

}  // namespace rispa::service
