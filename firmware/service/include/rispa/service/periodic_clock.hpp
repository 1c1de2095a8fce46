#pragma once
// Period source of the control loop. RealClock sleeps on CLOCK_MONOTONIC with absolute deadlines
// (no drift); VirtualClock jumps to the next deadline at once (for --virtual-time runs and tests).
// Both skip missed periods instead of bursting: if a wake-up is more than a period late, the
// deadline moves past "now" and the skipped periods are reported in TickInfo::missed_periods.

#include <cstdint>

namespace rispa::service {

struct TickInfo {
  uint64_t index = 0;        // period slot since the clock (re)started: scheduled_ns = start + index * period
  int64_t scheduled_ns = 0;  // start of this tick's slot (CLOCK_MONOTONIC or virtual time); after a
                             // stall, the newest slot that has begun (the older ones are skipped)
  int64_t wake_ns = 0;       // when the thread actually ran
  int64_t latency_ns = 0;    // wake_ns - scheduled_ns (0 for the virtual clock unless advanced)
  uint64_t missed_periods = 0;  // slots skipped before this tick because the previous one ran late
};

class PeriodicClock {
 public:
  virtual ~PeriodicClock() = default;
  // Blocks until the next deadline (real clock) and describes the tick. RT-safe.
  virtual TickInfo wait_next() noexcept = 0;
  [[nodiscard]] virtual int64_t now_ns() const noexcept = 0;
  [[nodiscard]] virtual int64_t period_ns() const noexcept = 0;
  // Re-anchors the schedule at now: the next tick is index 1, one period later. Called when the
  // loop starts (after self-test) so set-up time does not count as missed periods.
  virtual void restart() noexcept = 0;
};

// Pure scheduling step shared by both clocks. Given the deadline just reached and the current
// time, returns the next deadline (always > now_ns) and how many period slots were skipped.
struct NextDeadline {
  int64_t deadline_ns;
  uint64_t missed_periods;
};
NextDeadline advance_deadline(int64_t deadline_ns, int64_t now_ns, int64_t period_ns) noexcept;

class RealClock final : public PeriodicClock {
 public:
  explicit RealClock(int64_t period_ns);  // throws std::invalid_argument if period_ns <= 0
  TickInfo wait_next() noexcept override;
  [[nodiscard]] int64_t now_ns() const noexcept override;
  [[nodiscard]] int64_t period_ns() const noexcept override { return period_ns_; }
  void restart() noexcept override;

 private:
  int64_t period_ns_;
  int64_t next_deadline_ns_ = 0;
  uint64_t next_index_ = 1;
};

class VirtualClock final : public PeriodicClock {
 public:
  explicit VirtualClock(int64_t period_ns, int64_t start_ns = 0);  // throws if period_ns <= 0
  TickInfo wait_next() noexcept override;
  [[nodiscard]] int64_t now_ns() const noexcept override { return now_ns_; }
  [[nodiscard]] int64_t period_ns() const noexcept override { return period_ns_; }
  void restart() noexcept override;
  // Lets virtual time pass inside a tick (e.g. to simulate a slow cycle in tests).
  void advance_ns(int64_t duration_ns) noexcept { now_ns_ += duration_ns; }

 private:
  int64_t period_ns_;
  int64_t now_ns_;
  int64_t next_deadline_ns_ = 0;
  uint64_t next_index_ = 1;
};

// CLOCK_MONOTONIC in nanoseconds (vDSO, no system call, RT-safe).
int64_t monotonic_now_ns() noexcept;
// CLOCK_THREAD_CPUTIME_ID in nanoseconds: the CPU time the calling thread has used (RT-safe; a system call).
int64_t thread_cpu_now_ns() noexcept;

}  // namespace rispa::service
