#include <catch2/catch.hpp>
#include <chrono>
#include <thread>

#include "alloc_counter.hpp"
#include "rispa/service/periodic_clock.hpp"

using rispa::service::advance_deadline;
using rispa::service::RealClock;
using rispa::service::VirtualClock;

TEST_CASE("advance_deadline skips missed periods instead of bursting") {
  constexpr int64_t kPeriod = 20;
  CHECK(advance_deadline(100, 105, kPeriod).deadline_ns == 120);  // on time
  CHECK(advance_deadline(100, 105, kPeriod).missed_periods == 0);
  CHECK(advance_deadline(100, 119, kPeriod).missed_periods == 0);
  // Woke at 120: the slot at 120 has begun, so it is taken and counted as one skipped.
  CHECK(advance_deadline(100, 120, kPeriod).missed_periods == 1);
  CHECK(advance_deadline(100, 120, kPeriod).deadline_ns == 140);
  const auto late = advance_deadline(100, 155, kPeriod);  // 2.75 periods late
  CHECK(late.missed_periods == 2);
  CHECK(late.deadline_ns == 160);
}

TEST_CASE("virtual clock advances instantly and deterministically") {
  VirtualClock clock(20'000'000, 1'000);
  for (uint64_t i = 1; i <= 5; ++i) {
    const auto tick = clock.wait_next();
    CHECK(tick.index == i);
    CHECK(tick.scheduled_ns == 1'000 + static_cast<int64_t>(i) * 20'000'000);
    CHECK(tick.wake_ns == tick.scheduled_ns);
    CHECK(tick.latency_ns == 0);
    CHECK(tick.missed_periods == 0);
  }
  CHECK(clock.now_ns() == 1'000 + 5 * 20'000'000);

  // A 70 ms cycle: slots 6, 7 and 8 have begun by now; 8 is taken, 6 and 7 are skipped.
  clock.advance_ns(70'000'000);
  const auto late = clock.wait_next();
  CHECK(late.missed_periods == 2);
  CHECK(late.index == 8);
  CHECK(late.scheduled_ns == 1'000 + 8 * 20'000'000);
  CHECK(late.latency_ns == 10'000'000);
  const auto next = clock.wait_next();  // back on schedule, no burst
  CHECK(next.index == 9);
  CHECK(next.missed_periods == 0);
  CHECK(next.latency_ns == 0);

  clock.restart();
  CHECK(clock.wait_next().index == 1);
}

TEST_CASE("real clock sleeps to absolute deadlines and skips after a stall") {
  constexpr int64_t kPeriodNs = 2'000'000;
  RealClock clock(kPeriodNs);
  const int64_t start_ns = clock.now_ns();
  rispa::testing::AllocationCounter counter;
  const auto first = clock.wait_next();
  auto tick = first;
  for (int i = 0; i < 20; ++i) {
    const auto previous = tick;
    tick = clock.wait_next();
    CHECK(tick.latency_ns >= 0);
    CHECK(tick.wake_ns >= tick.scheduled_ns);
    CHECK(tick.index == previous.index + 1 + tick.missed_periods);
  }
  CHECK(counter.allocations() == 0);
  // Absolute deadlines: every tick sits on the grid of the first one, without drift.
  CHECK(tick.scheduled_ns - first.scheduled_ns == static_cast<int64_t>(tick.index - first.index) * kPeriodNs);
  CHECK(clock.now_ns() - start_ns >= 21 * kPeriodNs);

  std::this_thread::sleep_for(std::chrono::milliseconds(7));  // a 3.5-period stall
  const auto after_stall = clock.wait_next();
  CHECK(after_stall.missed_periods >= 2);
  CHECK(after_stall.latency_ns < kPeriodNs);  // the newest begun slot, not the stale one
  const auto resumed = clock.wait_next();
  CHECK(resumed.scheduled_ns ==
        after_stall.scheduled_ns + kPeriodNs * static_cast<int64_t>(1 + resumed.missed_periods));
}
