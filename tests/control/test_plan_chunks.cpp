// A non-periodic plan built in chunks ahead of the control thread: equal to the plan built in one sweep,
// bounded ring, the builder's lateness and its failures reported, never a silent hold.
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <iostream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "rispa/control/controller.hpp"
#include "rispa/control/program_plan.hpp"
#include "rispa/model/reference.hpp"
#include "rispa/model/reference_stream.hpp"
#include "rispa/model/ring_parameters.hpp"

using namespace rispa;
using namespace rispa::control;
using namespace std::chrono_literals;

namespace {

// A wave that never repeats within its duration (incommensurate sines), inside the stroke, then held.
class WaveReference final : public model::Reference {
 public:
  WaveReference(std::size_t hcs, double duration_s) : hcs_(hcs), duration_s_(duration_s) {}
  [[nodiscard]] std::size_t hcs_count() const noexcept override { return hcs_; }
  [[nodiscard]] double duration_s() const noexcept override { return duration_s_; }
  void sample(double t_s, std::span<model::ReferenceSample> out) const noexcept override {
    const double t = std::min(t_s, duration_s_);
    const double hold = t_s < duration_s_ ? 1.0 : 0.0;
    for (std::size_t i = 0; i < std::min(out.size(), hcs_); ++i) {
      const double phase = 0.7 * static_cast<double>(i);
      const double w1 = 2.0 * M_PI * 0.31, w2 = 2.0 * M_PI * 0.5 * std::sqrt(2.0);
      out[i].z_m = 0.008 + 0.004 * std::sin(w1 * t + phase) + 0.002 * std::sin(w2 * t);
      out[i].z_dot_m_s = hold * (0.004 * w1 * std::cos(w1 * t + phase) + 0.002 * w2 * std::cos(w2 * t));
      out[i].z_ddot_m_s2 =
          hold * (-0.004 * w1 * w1 * std::sin(w1 * t + phase) - 0.002 * w2 * w2 * std::sin(w2 * t));
    }
  }

 private:
  std::size_t hcs_;
  double duration_s_;
};

// The wave read forward, failing past `fail_after_s` (a trajectory file that broke while it ran).
class FailingStream final : public model::ReferenceStream {
 public:
  FailingStream(double duration_s, double fail_after_s) : wave_(5, duration_s), fail_after_s_(fail_after_s) {}
  [[nodiscard]] std::size_t hcs_count() const noexcept override { return 5; }
  [[nodiscard]] double duration_s() const noexcept override { return wave_.duration_s(); }
  void sample(double t_s, std::span<model::ReferenceSample> out) override {
    if (t_s > fail_after_s_)
      throw model::TrajectoryError("wave.csv:1234: the file changed since it was checked");
    wave_.sample(t_s, out);
  }

 private:
  WaveReference wave_;
  double fail_after_s_;
};

// Waits (as the daemon's loop does in virtual time) until the builder got to `sample`.
bool wait_ready(const ProgramPlan& plan, std::int64_t sample) {
  const auto give_up = std::chrono::steady_clock::now() + 10s;
  while (!plan.ready(sample)) {
    if (plan.input_failed() || std::chrono::steady_clock::now() > give_up) return false;
    std::this_thread::sleep_for(100us);
  }
  return true;
}

struct Difference {
  double u_ff_kpa = 0.0;
  double k_relative = 0.0;
};

// Every sample of `chunked` (read in order through its ring) against `whole`, at grid points and between.
Difference compare(const ProgramPlan& chunked, const ProgramPlan& whole) {
  Difference worst;
  const std::int64_t n = whole.horizon_samples();
  REQUIRE(chunked.horizon_samples() == n);
  for (std::int64_t k = 0; k < n + 20; ++k) {
    REQUIRE(wait_ready(chunked, k));
    for (std::size_t i = 0; i < whole.hcs_count(); ++i) {
      for (const double r_mm : {0.0, 3.3, 10.0, 17.5}) {
        for (const ControlMode mode : {ControlMode::fh_sdre, ControlMode::sdre}) {
          TickGains a, b;
          REQUIRE(chunked.gains(i, k, r_mm, mode, a));
          REQUIRE(whole.gains(i, k, r_mm, mode, b));
          worst.u_ff_kpa = std::max(worst.u_ff_kpa, std::abs(a.u_ff_kpa - b.u_ff_kpa));
          worst.k_relative = std::max(worst.k_relative, (a.k - b.k).norm() / b.k.norm());
        }
      }
      if (k < n) CHECK(chunked.reference_r_mm(i, k) == whole.reference_r_mm(i, k));
    }
  }
  return worst;
}

}  // namespace

TEST_CASE("A plan built in chunks ahead equals the plan of one sweep over the whole horizon",
          "[plan][chunks]") {
  const auto ring = model::RingParameters::defaults();
  ControllerConfig c;
  PlanOptions one_sweep;
  one_sweep.chunk_samples = 1'000'000;  // one chunk: the sweep from the true terminal over the whole horizon
  struct Case {
    const char* name;
    std::shared_ptr<const model::Reference> reference;
  };
  const Case cases[] = {
      {"trajectory-like wave, 90 s", std::make_shared<WaveReference>(5, 90.0)},
      {"regulation in T = 60 s", std::make_shared<model::RegulationReference>(
                                     std::vector<double>(5, 0.0), std::vector<double>(5, 0.012), 60.0)},
  };
  for (const Case& test : cases) {
    INFO(test.name);
    const auto whole = ProgramPlan::build(ring.hcs, c, *test.reference, one_sweep);
    REQUIRE(whole.plan);
    const auto chunked = ProgramPlan::build(ring, c, test.reference);  // 10 s chunks, 10 s lookahead, 4 slots
    REQUIRE(chunked.plan);
    const Difference d = compare(*chunked.plan, *whole.plan);
    std::cout << "[plan chunks] " << test.name << ": worst |u_ff difference| " << d.u_ff_kpa
              << " kPa, worst relative K difference " << d.k_relative << "\n";
    CHECK(d.u_ff_kpa < 1e-9);
    CHECK(d.k_relative < 1e-12);
  }
  // Too short a lookahead is visible: the comparison is not vacuous.
  PlanOptions short_lookahead;
  short_lookahead.lookahead_samples = 5;
  const auto wave = std::make_shared<WaveReference>(5, 90.0);
  const auto whole = ProgramPlan::build(ring.hcs, c, *wave, one_sweep);
  const auto truncated = ProgramPlan::build(ring, c, wave, short_lookahead);
  REQUIRE(truncated.plan);
  const double truncation_kpa = compare(*truncated.plan, *whole.plan).u_ff_kpa;
  std::cout << "[plan chunks] the wave with a lookahead of 5 samples: worst |u_ff difference| "
            << truncation_kpa << " kPa\n";
  CHECK(truncation_kpa > 1e-3);
}

TEST_CASE("A long plan keeps a ring of chunks: passed chunks go back to the builder", "[plan][chunks]") {
  const auto ring = model::RingParameters::defaults();
  const ControllerConfig c;
  PlanOptions options;
  options.chunk_samples = 50;
  options.lookahead_samples = 100;
  options.ring_slots = 3;
  const auto built = ProgramPlan::build(ring, c, std::make_shared<WaveReference>(5, 7200.0), options);  // 2 h
  REQUIRE(built.plan);
  const ProgramPlan& plan = *built.plan;
  CHECK(plan.horizon_samples() == 360'000);
  TickGains g;
  // The builder fills the ring ahead (three chunks) and waits for the control thread to pass one.
  REQUIRE(wait_ready(plan, 0));
  std::this_thread::sleep_for(50ms);
  CHECK(plan.gains(0, 149, 5.0, ControlMode::fh_sdre, g));
  CHECK_FALSE(plan.gains(0, 150, 5.0, ControlMode::fh_sdre, g));
  // Reading on (the control thread's pace does not matter) to two hours.
  for (std::int64_t k = 0; k < 360'000; k += 25) REQUIRE(wait_ready(plan, k));
  CHECK_FALSE(plan.gains(0, 0, 5.0, ControlMode::fh_sdre, g));  // handed back and overwritten
  REQUIRE(wait_ready(plan, 360'000));                           // the end: the hold of the final reference
  CHECK(plan.gains(0, 400'000, 5.0, ControlMode::fh_sdre, g));
  CHECK(std::isfinite(plan.reference_r_mm(0, 360'000)));
}

TEST_CASE("A builder that falls behind: the controller vents and says so, never a silent hold",
          "[plan][chunks]") {
  const auto ring = model::RingParameters::defaults();
  const ControllerConfig c;
  PlanOptions slow;
  slow.chunk_samples = 5;  // 0.1 s per chunk...
  slow.lookahead_samples = 50;
  slow.builder_delay = 300ms;  // ... built in 0.3 s: three times slower than real time
  const auto built = ProgramPlan::build(ring, c, std::make_shared<WaveReference>(5, 60.0), slow);
  REQUIRE(built.plan);
  const ProgramPlan& plan = *built.plan;
  Controller controller(5);
  std::vector<double> r(5, 0.0), p(5, 0.0), command(5, 1.0);
  REQUIRE(controller.arm(plan, r, p) == ControlStatus::ok);
  ControlStatus status = ControlStatus::ok;
  std::int64_t k = 0;
  for (; k < 3000 && status == ControlStatus::ok; ++k) {  // at 50 Hz in real time
    status = controller.update(plan, static_cast<double>(k) * 0.02, r, p, command);
    std::this_thread::sleep_for(20ms);
  }
  CHECK(status == ControlStatus::plan_not_ready);
  CHECK(k > 5);    // the first chunk was there
  CHECK(k < 100);  // and the lateness showed within two seconds
  for (const double value : command) CHECK(value == 0.0);
}

TEST_CASE("A reference that fails while the plan is built ahead stops the builder and is reported",
          "[plan][chunks]") {
  const auto ring = model::RingParameters::defaults();
  const ControllerConfig c;
  std::string reported;
  std::atomic<int> reports{0};
  PlanOptions options;
  options.on_input_error = [&](const std::string& problem) {
    reported = problem;
    ++reports;
  };
  const auto built = ProgramPlan::build(ring, c, std::make_unique<FailingStream>(600.0, 45.0), options);
  REQUIRE(built.plan);
  const ProgramPlan& plan = *built.plan;
  for (std::int64_t k = 0; k < 30'000 && !plan.input_failed(); k += 50) (void)wait_ready(plan, k);
  REQUIRE(plan.input_failed());
  CHECK(reports == 1);
  CHECK(reported == "wave.csv:1234: the file changed since it was checked");
  CHECK_FALSE(plan.ready(3000));  // 60 s: beyond what was built
  // Failing in the first chunk is an error of build() itself: nothing moves.
  const auto early = ProgramPlan::build(ring, c, std::make_unique<FailingStream>(600.0, 1.0));
  CHECK_FALSE(early.plan);
  CHECK(early.error == "wave.csv:1234: the file changed since it was checked");
}
