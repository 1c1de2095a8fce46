#include "rispa/service/periodic_clock.hpp"

#include <cerrno>
#include <ctime>
#include <stdexcept>

namespace rispa::service {
namespace {

constexpr int64_t kNsPerSecond = 1'000'000'000;

int64_t checked_period(int64_t period_ns) {
  if (period_ns <= 0) throw std::invalid_argument("clock period must be positive");
  return period_ns;
}

timespec to_timespec(int64_t ns) noexcept {
  return timespec{static_cast<time_t>(ns / kNsPerSecond), static_cast<long>(ns % kNsPerSecond)};
}

// Builds the tick for a wake-up at wake_ns (>= next_deadline_ns) and advances the schedule. If
// whole periods went by, the tick takes the newest slot that has begun and the others are skipped.
TickInfo take_tick(int64_t& next_deadline_ns, uint64_t& next_index, int64_t wake_ns,
                   int64_t period_ns) noexcept {
  const NextDeadline next = advance_deadline(next_deadline_ns, wake_ns, period_ns);
  TickInfo tick;
  tick.missed_periods = next.missed_periods;
  tick.index = next_index + next.missed_periods;
  tick.scheduled_ns = next.deadline_ns - period_ns;
  tick.wake_ns = wake_ns;
  tick.latency_ns = wake_ns - tick.scheduled_ns;
  next_deadline_ns = next.deadline_ns;
  next_index = tick.index + 1;
  return tick;
}

}  // namespace

int64_t monotonic_now_ns() noexcept {
  timespec now{};
  ::clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<int64_t>(now.tv_sec) * kNsPerSecond + static_cast<int64_t>(now.tv_nsec);
}

int64_t thread_cpu_now_ns() noexcept {
  timespec now{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<int64_t>(now.tv_sec) * kNsPerSecond + static_cast<int64_t>(now.tv_nsec);
}

NextDeadline advance_deadline(int64_t deadline_ns, int64_t now_ns, int64_t period_ns) noexcept {
  const int64_t next = deadline_ns + period_ns;
  if (next > now_ns) return {next, 0};
  // Late by a period or more: jump to the first slot after now instead of running the missed
  // cycles back to back (a burst of stale cycles would only make the actuation worse).
  const int64_t skipped = (now_ns - next) / period_ns + 1;
  return {next + skipped * period_ns, static_cast<uint64_t>(skipped)};
}

RealClock::RealClock(int64_t period_ns) : period_ns_(checked_period(period_ns)) { restart(); }

int64_t RealClock::now_ns() const noexcept { return monotonic_now_ns(); }

void RealClock::restart() noexcept {
  next_deadline_ns_ = monotonic_now_ns() + period_ns_;
  next_index_ = 1;
}

TickInfo RealClock::wait_next() noexcept {
  const timespec deadline = to_timespec(next_deadline_ns_);
  // Absolute deadline: an interrupted sleep (EINTR) simply sleeps again to the same instant.
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
  }
  return take_tick(next_deadline_ns_, next_index_, monotonic_now_ns(), period_ns_);
}

VirtualClock::VirtualClock(int64_t period_ns, int64_t start_ns)
    : period_ns_(checked_period(period_ns)), now_ns_(start_ns) {
  restart();
}

void VirtualClock::restart() noexcept {
  next_deadline_ns_ = now_ns_ + period_ns_;
  next_index_ = 1;
}

TickInfo VirtualClock::wait_next() noexcept {
  if (now_ns_ < next_deadline_ns_) now_ns_ = next_deadline_ns_;  // sleeping takes no time
  return take_tick(next_deadline_ns_, next_index_, now_ns_, period_ns_);
}

}  // namespace rispa::service
