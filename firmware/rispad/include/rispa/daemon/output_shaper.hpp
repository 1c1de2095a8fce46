#pragma once
// The last stage before the DAC: a rate limit on the commanded pressure, then saturation to
// 0 <= p <= p_max per channel (saturation last, so nothing can leave outside the bounds).
// Venting bypasses the rate limit: the safe state must be immediate.

#include <cstddef>
#include <span>
#include <vector>

namespace rispa::daemon {

class OutputShaper {
 public:
  OutputShaper(std::vector<double> p_max_kpa, double rate_limit_kpa_per_s);

  // Shapes `command_kpa` in place for a period of `period_s`; a non-finite command vents that channel.
  void shape(std::span<double> command_kpa, double period_s) noexcept;
  // Commands zero everywhere and restarts the rate limit from zero.
  void vent(std::span<double> command_kpa) noexcept;
  [[nodiscard]] std::span<const double> last_kpa() const noexcept { return last_kpa_; }

 private:
  std::vector<double> p_max_kpa_;
  double rate_limit_kpa_per_s_;
  std::vector<double> last_kpa_;
};

}  // namespace rispa::daemon
