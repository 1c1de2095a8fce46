#pragma once
// The real-time controller: per HCS a Kalman filter (HcsEstimator, estimator.hpp) and the FH-SDRE (or SDRE)
// law from a ProgramPlan's Riccati table. update() is noexcept and allocation-free; the plan is passed in on
// every tick, so a program switch is a swap of the plan pointer between two ticks (the estimator state
// carries over).
//
// Units at this boundary are the data path's (mm from the sensor driver, kPa to the valve node), the same the
// controller works in: mm, mm/s, rad, rad/s, kPa. Nothing is converted on the way through.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "rispa/control/estimator.hpp"
#include "rispa/control/program_plan.hpp"

namespace rispa::control {

enum class ControlStatus {
  ok,
  not_armed,         // arm() was not called: commands are 0 (vent)
  size_mismatch,     // spans do not match hcs_count() of the controller and the plan
  non_finite_input,  // a NaN/inf measurement or pressure: commands are 0 (vent), estimator untouched
  plan_not_ready,    // the plan's builder has not built this sample's gains yet: commands are 0 (vent)
};
constexpr const char* describe(ControlStatus s) noexcept {
  switch (s) {
    case ControlStatus::ok:
      return "ok";
    case ControlStatus::not_armed:
      return "controller not armed";
    case ControlStatus::size_mismatch:
      return "span sizes do not match the HCS count";
    case ControlStatus::non_finite_input:
      return "non-finite measurement or pressure";
    case ControlStatus::plan_not_ready:
      return "the plan is not built this far yet";
  }
  return "unknown";
}

// The estimated mechanical state of one HCS.
struct HcsEstimate {
  double r_mm;
  double r_dot_mm_s;
  double theta_rad;
  double theta_dot_rad_s;
};

class Controller {
 public:
  explicit Controller(
      std::size_t hcs_count);  // allocates the per-HCS state; everything later is allocation-free

  [[nodiscard]] std::size_t hcs_count() const noexcept { return state_.size(); }

  // Bumpless start: the estimator starts at rest at the measured r with the applied pressure, the disturbance
  // estimate explaining any static mismatch between them. Returns size_mismatch / non_finite_input on bad
  // spans.
  ControlStatus arm(const ProgramPlan& plan, std::span<const double> measured_r_mm,
                    std::span<const double> applied_pressure_kpa) noexcept;
  void disarm() noexcept;
  [[nodiscard]] bool armed() const noexcept { return armed_; }

  // One tick at time t_s since the plan's program started. `applied_pressure_kpa` is the set-point that was
  // applied over the last period (after any limiting downstream). Writes the saturated set-points to
  // command_kpa.
  ControlStatus update(const ProgramPlan& plan, double t_s, std::span<const double> measured_r_mm,
                       std::span<const double> applied_pressure_kpa, std::span<double> command_kpa) noexcept;

  [[nodiscard]] HcsEstimate estimate(std::size_t i) const noexcept;
  [[nodiscard]] double disturbance_estimate_kpa(std::size_t i) const noexcept;

 private:
  std::vector<HcsEstimator> state_;
  bool armed_ = false;
};

}  // namespace rispa::control
