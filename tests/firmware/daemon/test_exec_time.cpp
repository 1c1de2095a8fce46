// What a period's execution time (exec_us) and an overrun mean in each mode: real time counts the wall
// clock from wake-up to the end of the cycle's work, since the deadline is on that clock; virtual time has no
// deadline, so it counts the control thread's own CPU time, and a thread taken off the CPU (preempted, RT
// throttled) is no overrun there.
#include <time.h>

#include <catch2/catch.hpp>
#include <memory>

#include "sim_rig.hpp"

using rispa::daemon::State;
using rispa::testing::SimRig;

namespace {

constexpr int64_t kStallNs = 30'000'000;  // longer than the 20 ms period
constexpr int kStalledPeriod = 40;

// The rig's hardware, except that one period's read() stalls for 30 ms: off the CPU (a sleep, as when the
// thread is preempted or throttled) or on it (busy, as a slow computation).
class StallingHardware final : public rispa::daemon::Hardware {
 public:
  StallingHardware(rispa::daemon::Hardware& inner, bool on_cpu) : inner_(&inner), on_cpu_(on_cpu) {}

  std::vector<std::string> initialise(std::chrono::nanoseconds now) override {
    return inner_->initialise(now);
  }
  void read(std::chrono::nanoseconds now, rispa::daemon::Measurement& out) noexcept override {
    if (++reads_ == kStalledPeriod) stall();
    inner_->read(now, out);
  }
  bool write(std::span<const double> pressure_kpa, bool valve_enable,
             std::chrono::nanoseconds now) noexcept override {
    return inner_->write(pressure_kpa, valve_enable, now);
  }
  void advance(std::chrono::nanoseconds now, std::chrono::nanoseconds period) noexcept override {
    inner_->advance(now, period);
  }
  void vent_now(std::chrono::nanoseconds now) noexcept override { inner_->vent_now(now); }
  void stop() noexcept override { inner_->stop(); }
  [[nodiscard]] bool has_truth() const noexcept override { return inner_->has_truth(); }
  void truth(std::span<double> position_mm) const noexcept override { inner_->truth(position_mm); }
  [[nodiscard]] std::string status() const override { return inner_->status(); }

 private:
  static int64_t now_ns(clockid_t clock) noexcept {
    timespec t{};
    ::clock_gettime(clock, &t);
    return static_cast<int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
  }
  void stall() const noexcept {
    if (!on_cpu_) {
      const timespec pause{0, kStallNs};
      ::nanosleep(&pause, nullptr);
      return;
    }
    const int64_t start_ns = now_ns(CLOCK_THREAD_CPUTIME_ID);
    while (now_ns(CLOCK_THREAD_CPUTIME_ID) - start_ns < kStallNs) {
    }
  }

  rispa::daemon::Hardware* inner_;
  bool on_cpu_;
  int reads_ = 0;
};

rispa::service::TimingSnapshot run(bool virtual_time, bool on_cpu) {
  SimRig rig(
      SimRig::from_json(R"({"type":"regulation","target_mm":[10],"time_s":5})"), {}, virtual_time,
      [on_cpu](rispa::daemon::Hardware& inner) { return std::make_unique<StallingHardware>(inner, on_cpu); });
  rig.step(2 * kStalledPeriod);
  REQUIRE(rig.loop().state() == State::running);
  return rig.timing().snapshot();
}

}  // namespace

TEST_CASE("exec time: in virtual time a period off the CPU is no overrun, a period busy on it is",
          "[daemon]") {
  const rispa::service::TimingSnapshot off_cpu = run(true, false);
  INFO("exec max " << off_cpu.exec.max_ns / 1000 << " us");
  CHECK(off_cpu.overruns == 0);
  CHECK(off_cpu.exec.max_ns < kStallNs / 2);
  const rispa::service::TimingSnapshot busy = run(true, true);
  CHECK(busy.overruns == 1);
  CHECK(busy.exec.max_ns >= kStallNs);
}

TEST_CASE("exec time: in real time a period off the CPU is an overrun (the deadline is on the wall clock)",
          "[daemon]") {
  const rispa::service::TimingSnapshot off_cpu = run(false, false);
  CHECK(off_cpu.overruns == 1);
  CHECK(off_cpu.exec.max_ns >= kStallNs);
}
