#pragma once
// Wake-up latency and execution-time statistics of the control loop.
// Only the control thread calls record() (noexcept, no locks, no allocation); any other thread
// takes a consistent snapshot() through a seqlock (every field is an atomic accessed relaxed, so
// the copy is race-free; the sequence number tells the reader to retry a torn copy). Percentiles
// and JSON are computed from the snapshot, off the control thread.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>

#include "rispa/service/periodic_clock.hpp"

namespace rispa::service {

// Linear bins of 1 µs (latency) or 10 µs (execution time); values past the last bin go to an
// overflow count, and the exact maximum is kept, so percentiles there report the maximum.
inline constexpr int64_t kLatencyBinNs = 1'000;
inline constexpr std::size_t kLatencyBins = 1'000;  // 0 .. 1 ms
inline constexpr int64_t kExecBinNs = 10'000;
inline constexpr std::size_t kExecBins = 2'000;  // 0 .. 20 ms (one 50 Hz period)

template <std::size_t Bins>
struct HistogramSnapshot {
  int64_t bin_width_ns = 0;
  std::array<uint64_t, Bins> bins{};
  uint64_t overflow = 0;
  uint64_t count = 0;
  int64_t min_ns = 0;  // 0 when count == 0
  int64_t max_ns = 0;
  int64_t sum_ns = 0;

  [[nodiscard]] double mean_ns() const noexcept;
  // Upper edge of the bin holding the q-quantile (q in [0, 1]), capped at max_ns; 0 when empty.
  [[nodiscard]] int64_t percentile_ns(double q) const noexcept;
  [[nodiscard]] nlohmann::json to_json() const;  // microseconds: count, min/mean/max, p50/p99/p999
};

struct TimingSnapshot {
  int64_t period_ns = 0;
  uint64_t ticks = 0;           // recorded cycles
  uint64_t overruns = 0;        // cycles that ended after the next deadline (latency + exec > period)
  uint64_t missed_periods = 0;  // period slots skipped by the clock
  HistogramSnapshot<kLatencyBins> latency;
  HistogramSnapshot<kExecBins> exec;

  // {"period_us", "ticks", "overruns", "missed_periods", "latency_us": {...}, "exec_us": {...}}
  [[nodiscard]] nlohmann::json to_json() const;
};

class TimingStats {
 public:
  explicit TimingStats(int64_t period_ns);  // throws std::invalid_argument if period_ns <= 0

  // Control thread only. exec_ns: time from wake-up to the end of the cycle's work.
  void record(const TickInfo& tick, int64_t exec_ns) noexcept;
  // Control thread only (or while the loop is stopped): zeroes every counter.
  void reset() noexcept;

  // Any thread. Retries while the control thread is mid-update (a few µs at most).
  [[nodiscard]] TimingSnapshot snapshot() const;

 private:
  template <std::size_t Bins>
  struct Histogram {
    std::array<std::atomic<uint64_t>, Bins> bins{};
    std::atomic<uint64_t> overflow{0};
    std::atomic<uint64_t> count{0};
    std::atomic<int64_t> min_ns{0};
    std::atomic<int64_t> max_ns{0};
    std::atomic<int64_t> sum_ns{0};
  };
  template <std::size_t Bins>
  static void add(Histogram<Bins>& h, int64_t bin_width_ns, int64_t value_ns) noexcept;
  template <std::size_t Bins>
  static void clear(Histogram<Bins>& h) noexcept;
  template <std::size_t Bins>
  static void copy(const Histogram<Bins>& h, HistogramSnapshot<Bins>& out) noexcept;

  int64_t period_ns_;
  std::atomic<uint64_t> sequence_{0};  // odd while record()/reset() is writing
  std::atomic<uint64_t> ticks_{0};
  std::atomic<uint64_t> overruns_{0};
  std::atomic<uint64_t> missed_periods_{0};
  Histogram<kLatencyBins> latency_;
  Histogram<kExecBins> exec_;
};

}  // namespace rispa::service
