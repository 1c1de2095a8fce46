#include "rispa/service/timing_stats.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rispa::service {
namespace {

constexpr auto kRelaxed = std::memory_order_relaxed;

double to_us(double ns) noexcept { return ns / 1000.0; }

// Single writer: a load and a store instead of a read-modify-write (no locked instruction).
template <typename A, typename V>
void bump(A& counter, V by) noexcept {
  counter.store(counter.load(kRelaxed) + by, kRelaxed);
}

}  // namespace

template <std::size_t Bins>
double HistogramSnapshot<Bins>::mean_ns() const noexcept {
  return count == 0 ? 0.0 : static_cast<double>(sum_ns) / static_cast<double>(count);
}

template <std::size_t Bins>
int64_t HistogramSnapshot<Bins>::percentile_ns(double q) const noexcept {
  if (count == 0) return 0;
  q = std::clamp(q, 0.0, 1.0);
  // Smallest bin whose cumulative count reaches ceil(q * count) (at least the first sample).
  const auto rank = std::max<uint64_t>(1, static_cast<uint64_t>(std::ceil(q * static_cast<double>(count))));
  uint64_t cumulative = 0;
  for (std::size_t i = 0; i < Bins; ++i) {
    cumulative += bins[i];
    if (cumulative >= rank) return std::min(static_cast<int64_t>(i + 1) * bin_width_ns, max_ns);
  }
  return max_ns;  // in the overflow: the maximum is the only bound known
}

template <std::size_t Bins>
nlohmann::json HistogramSnapshot<Bins>::to_json() const {
  return {
      {"count", count},
      {"min_us", to_us(static_cast<double>(min_ns))},
      {"mean_us", to_us(mean_ns())},
      {"max_us", to_us(static_cast<double>(max_ns))},
      {"p50_us", to_us(static_cast<double>(percentile_ns(0.5)))},
      {"p99_us", to_us(static_cast<double>(percentile_ns(0.99)))},
      {"p999_us", to_us(static_cast<double>(percentile_ns(0.999)))},
      {"bin_us", to_us(static_cast<double>(bin_width_ns))},
      {"overflow", overflow},
  };
}

template struct HistogramSnapshot<kLatencyBins>;
template struct HistogramSnapshot<kExecBins>;

nlohmann::json TimingSnapshot::to_json() const {
  return {
      {"period_us", to_us(static_cast<double>(period_ns))},
      {"ticks", ticks},
      {"overruns", overruns},
      {"missed_periods", missed_periods},
      {"latency_us", latency.to_json()},
      {"exec_us", exec.to_json()},
  };
}

TimingStats::TimingStats(int64_t period_ns) : period_ns_(period_ns) {
  if (period_ns <= 0) throw std::invalid_argument("timing statistics: period must be positive");
}

template <std::size_t Bins>
void TimingStats::add(Histogram<Bins>& h, int64_t bin_width_ns, int64_t value_ns) noexcept {
  value_ns = std::max<int64_t>(value_ns, 0);
  const auto bin = static_cast<std::size_t>(value_ns / bin_width_ns);
  if (bin < Bins) {
    bump(h.bins[bin], uint64_t{1});
  } else {
    bump(h.overflow, uint64_t{1});
  }
  const uint64_t count = h.count.load(kRelaxed);
  if (count == 0 || value_ns < h.min_ns.load(kRelaxed)) h.min_ns.store(value_ns, kRelaxed);
  if (value_ns > h.max_ns.load(kRelaxed)) h.max_ns.store(value_ns, kRelaxed);
  bump(h.sum_ns, value_ns);
  h.count.store(count + 1, kRelaxed);
}

template <std::size_t Bins>
void TimingStats::clear(Histogram<Bins>& h) noexcept {
  for (auto& bin : h.bins) bin.store(0, kRelaxed);
  h.overflow.store(0, kRelaxed);
  h.count.store(0, kRelaxed);
  h.min_ns.store(0, kRelaxed);
  h.max_ns.store(0, kRelaxed);
  h.sum_ns.store(0, kRelaxed);
}

template <std::size_t Bins>
void TimingStats::copy(const Histogram<Bins>& h, HistogramSnapshot<Bins>& out) noexcept {
  for (std::size_t i = 0; i < Bins; ++i) out.bins[i] = h.bins[i].load(kRelaxed);
  out.overflow = h.overflow.load(kRelaxed);
  out.count = h.count.load(kRelaxed);
  out.min_ns = h.min_ns.load(kRelaxed);
  out.max_ns = h.max_ns.load(kRelaxed);
  out.sum_ns = h.sum_ns.load(kRelaxed);
}

// Seqlock writer: odd sequence while the fields change. The release fence keeps the field
// stores after the odd mark; the final release store keeps them before the even mark.
void TimingStats::record(const TickInfo& tick, int64_t exec_ns) noexcept {
  const uint64_t sequence = sequence_.load(kRelaxed);
  sequence_.store(sequence + 1, kRelaxed);
  std::atomic_thread_fence(std::memory_order_release);

  bump(ticks_, uint64_t{1});
  bump(missed_periods_, tick.missed_periods);
  // The cycle overran if its work ended after the next deadline.
  if (tick.latency_ns + exec_ns > period_ns_) bump(overruns_, uint64_t{1});
  add(latency_, kLatencyBinNs, tick.latency_ns);
  add(exec_, kExecBinNs, exec_ns);

  sequence_.store(sequence + 2, std::memory_order_release);
}

void TimingStats::reset() noexcept {
  const uint64_t sequence = sequence_.load(kRelaxed);
  sequence_.store(sequence + 1, kRelaxed);
  std::atomic_thread_fence(std::memory_order_release);
  ticks_.store(0, kRelaxed);
  overruns_.store(0, kRelaxed);
  missed_periods_.store(0, kRelaxed);
  clear(latency_);
  clear(exec_);
  sequence_.store(sequence + 2, std::memory_order_release);
}

TimingSnapshot TimingStats::snapshot() const {
  TimingSnapshot out;
  out.period_ns = period_ns_;
  out.latency.bin_width_ns = kLatencyBinNs;
  out.exec.bin_width_ns = kExecBinNs;
  for (;;) {
    const uint64_t before = sequence_.load(std::memory_order_acquire);
    if ((before & 1U) != 0) continue;  // writer inside record(): its update takes microseconds
    out.ticks = ticks_.load(kRelaxed);
    out.overruns = overruns_.load(kRelaxed);
    out.missed_periods = missed_periods_.load(kRelaxed);
    copy(latency_, out.latency);
    copy(exec_, out.exec);
    std::atomic_thread_fence(std::memory_order_acquire);
    if (sequence_.load(kRelaxed) == before) return out;
  }
}

}  // namespace rispa::service
