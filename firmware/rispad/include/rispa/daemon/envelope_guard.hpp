#pragma once
// Safety envelope independent of the controller (board.md "Safety"): a measured pressure above
// p_trip or a position outside the stroke guard, persisting for N consecutive periods, trips.
// The trip is latched with its channel and cause until reset(). Allocation-free after construction.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "rispa/daemon/fault.hpp"

namespace rispa::daemon {

struct EnvelopeLimits {
  double p_trip_kpa = 55.0;
  double stroke_min_mm = -3.0;
  double stroke_max_mm = 23.0;
  int persistence_periods = 3;
};

struct EnvelopeTrip {
  Fault cause = Fault::envelope_pressure;
  std::size_t channel = 0;
  double value = 0.0;  // kPa or mm, whichever tripped
};

class EnvelopeGuard {
 public:
  EnvelopeGuard(const EnvelopeLimits& limits, std::size_t channel_count);

  // One period's measurements. Returns true while tripped (the period that trips included).
  bool check(std::span<const double> pressure_kpa, std::span<const double> position_mm) noexcept;
  [[nodiscard]] bool tripped() const noexcept { return tripped_; }
  [[nodiscard]] const EnvelopeTrip& trip() const noexcept { return trip_; }
  void reset() noexcept;

 private:
  bool count(std::vector<int>& counter, std::size_t channel, bool outside, Fault cause,
             double value) noexcept;

  EnvelopeLimits limits_;
  std::vector<int> pressure_count_;
  std::vector<int> stroke_count_;
  bool tripped_ = false;
  EnvelopeTrip trip_;
};

}  // namespace rispa::daemon
