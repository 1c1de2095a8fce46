#include "rispa/daemon/output_shaper.hpp"

#include <algorithm>
#include <cmath>

namespace rispa::daemon {

OutputShaper::OutputShaper(std::vector<double> p_max_kpa, double rate_limit_kpa_per_s)
    : p_max_kpa_(std::move(p_max_kpa)),
      rate_limit_kpa_per_s_(rate_limit_kpa_per_s),
      last_kpa_(p_max_kpa_.size(), 0.0) {}

void OutputShaper::shape(std::span<double> command_kpa, double period_s) noexcept {
  const double max_step_kpa = rate_limit_kpa_per_s_ * period_s;
  const std::size_t n = std::min(command_kpa.size(), last_kpa_.size());
  for (std::size_t i = 0; i < n; ++i) {
    double p = std::isfinite(command_kpa[i]) ? command_kpa[i] : 0.0;
    p = std::clamp(p, last_kpa_[i] - max_step_kpa, last_kpa_[i] + max_step_kpa);
    p = std::clamp(p, 0.0, p_max_kpa_[i]);
    command_kpa[i] = p;
    last_kpa_[i] = p;
  }
  for (std::size_t i = n; i < command_kpa.size(); ++i) command_kpa[i] = 0.0;
}

void OutputShaper::vent(std::span<double> command_kpa) noexcept {
  std::fill(command_kpa.begin(), command_kpa.end(), 0.0);
  std::fill(last_kpa_.begin(), last_kpa_.end(), 0.0);
}

}  // namespace rispa::daemon
