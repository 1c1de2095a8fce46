#include <atomic>
#include <catch2/catch.hpp>
#include <memory>
#include <numeric>
#include <thread>

#include "alloc_counter.hpp"
#include "rispa/service/timing_stats.hpp"

using rispa::service::TickInfo;
using rispa::service::TimingStats;

namespace {

constexpr int64_t kPeriodNs = 20'000'000;

TickInfo tick_with_latency(int64_t latency_ns, uint64_t missed = 0) {
  TickInfo tick;
  tick.latency_ns = latency_ns;
  tick.missed_periods = missed;
  return tick;
}

}  // namespace

TEST_CASE("timing stats give min, max, mean and percentiles from the histograms") {
  auto stats = std::make_unique<TimingStats>(kPeriodNs);
  // Latencies 1..100 µs (+0.5 µs inside the bin), execution 1 ms each.
  for (int64_t us = 1; us <= 100; ++us) stats->record(tick_with_latency(us * 1000 + 500), 1'000'000);
  const auto snap = stats->snapshot();
  CHECK(snap.ticks == 100);
  CHECK(snap.latency.count == 100);
  CHECK(snap.latency.min_ns == 1'500);
  CHECK(snap.latency.max_ns == 100'500);
  CHECK(snap.latency.mean_ns() == Approx(51'000.0));
  CHECK(snap.latency.percentile_ns(0.5) == 51'000);  // 50th sample is in bin [50, 51) µs
  CHECK(snap.latency.percentile_ns(0.99) == 100'000);
  CHECK(snap.latency.percentile_ns(1.0) == 100'500);  // capped at the exact maximum
  CHECK(snap.exec.percentile_ns(0.5) == 1'000'000);   // bin edge 1.01 ms, capped at the maximum
  CHECK(snap.overruns == 0);
  CHECK(snap.missed_periods == 0);
}

TEST_CASE("timing stats count overruns, missed periods and overflow") {
  auto stats = std::make_unique<TimingStats>(kPeriodNs);
  stats->record(tick_with_latency(50'000), 19'000'000);     // ends before the next deadline
  stats->record(tick_with_latency(2'000'000), 19'000'000);  // 2 ms late + 19 ms: overran
  stats->record(tick_with_latency(10'000, 3), 30'000'000);  // 3 slots skipped, exec > period
  const auto snap = stats->snapshot();
  CHECK(snap.overruns == 2);
  CHECK(snap.missed_periods == 3);
  CHECK(snap.latency.overflow == 1);  // 2 ms > the 1 ms latency range
  CHECK(snap.exec.overflow == 1);     // 30 ms > the 20 ms execution range
  CHECK(snap.latency.percentile_ns(1.0) == 2'000'000);
  CHECK(snap.exec.max_ns == 30'000'000);

  const auto snapshot_json = snap.to_json();
  CHECK(snapshot_json["period_us"].get<double>() == 20'000.0);
  CHECK(snapshot_json["overruns"].get<int>() == 2);
  CHECK(snapshot_json["latency_us"]["max_us"].get<double>() == 2'000.0);
  CHECK(snapshot_json["exec_us"]["count"].get<int>() == 3);
  CHECK(snapshot_json["exec_us"].contains("p99_us"));

  stats->reset();
  CHECK(stats->snapshot().ticks == 0);
  CHECK(stats->snapshot().latency.max_ns == 0);
}

TEST_CASE("timing stats record does not allocate") {
  auto stats = std::make_unique<TimingStats>(kPeriodNs);
  rispa::testing::AllocationCounter counter;
  for (int64_t i = 0; i < 10'000; ++i) stats->record(tick_with_latency(i * 100), i * 1'000);
  CHECK(counter.allocations() == 0);
}

TEST_CASE("timing snapshots are consistent while the control thread records") {
  auto stats = std::make_unique<TimingStats>(kPeriodNs);
  constexpr int kSnapshots = 3000;
  std::atomic<int> snapshots{0};
  std::atomic<bool> done{false};
  // The control thread keeps recording until the reader has its snapshots, so they overlap.
  std::thread control([&] {
    for (int64_t i = 0; snapshots.load() < kSnapshots; ++i) {
      stats->record(tick_with_latency((i % 1500) * 1000), (i % 300) * 10'000);
    }
    done = true;
  });
  int torn = 0;
  while (snapshots.load() < kSnapshots) {
    const auto snap = stats->snapshot();
    const uint64_t binned = std::accumulate(snap.latency.bins.begin(), snap.latency.bins.end(), uint64_t{0});
    if (binned + snap.latency.overflow != snap.latency.count || snap.exec.count != snap.ticks ||
        snap.latency.count != snap.ticks) {
      ++torn;
    }
    ++snapshots;
  }
  control.join();
  CHECK(torn == 0);
  CHECK(done);
}
