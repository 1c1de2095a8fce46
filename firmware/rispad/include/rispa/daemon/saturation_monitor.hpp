#pragma once
// Time each channel spends at its pressure limit: the total, and the current stretch against a warning and a
// fault threshold. A target out of the rig's reach (a stiffer rig, a weak supply) otherwise holds p_max for
// ever with no flag. Counted in loop periods; allocation-free after construction (the control thread calls
// update()).

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace rispa::daemon {

struct SaturationLimits {
  double warn_s = 5.0;   // a stretch this long is reported once (0: never)
  double fault_s = 0.0;  // a stretch this long is a fault (0: never)
};

// What one period crossed, by HCS (1-based; 0: none).
struct SaturationEvents {
  std::size_t warn_hcs = 0;
  std::size_t fault_hcs = 0;
  double stretch_s = 0.0;  // of the HCS reported
};

class SaturationMonitor {
 public:
  // limit_kpa: per channel, the pressure the commands saturate at.
  SaturationMonitor(std::vector<double> limit_kpa, SaturationLimits limits, double period_s);

  // One period with these commands (after saturation); while not actuating no channel is saturated.
  SaturationEvents update(std::span<const double> command_kpa, bool actuating) noexcept;
  [[nodiscard]] double saturated_s(std::size_t i) const noexcept;  // since start
  [[nodiscard]] double stretch_s(std::size_t i) const noexcept;    // the current stretch
  [[nodiscard]] double limit_kpa(std::size_t i) const noexcept { return limit_kpa_[i]; }

 private:
  std::vector<double> limit_kpa_;
  double period_s_;
  int64_t warn_periods_;   // 0: never
  int64_t fault_periods_;  // 0: never
  std::vector<int64_t> total_periods_;
  std::vector<int64_t> stretch_periods_;
};

}  // namespace rispa::daemon
