#include <cmath>
#include <stdexcept>

#include "rispa/model/reference.hpp"
#include "smoothstep.hpp"

namespace rispa::model {

RegulationReference::RegulationReference(std::vector<double> start_m, std::vector<double> targets_m,
                                         double prescribed_time_s, double start_time_s, RegulationShape shape)
    : start_m_(std::move(start_m)),
      targets_m_(std::move(targets_m)),
      prescribed_time_s_(prescribed_time_s),
      start_time_s_(start_time_s),
      shape_(shape) {
  if (start_m_.size() != targets_m_.size()) {
    throw std::invalid_argument("regulation reference: " + std::to_string(start_m_.size()) +
                                " start positions for " + std::to_string(targets_m_.size()) + " targets");
  }
  if (!(prescribed_time_s_ > 0.0) || !std::isfinite(prescribed_time_s_) || !std::isfinite(start_time_s_)) {
    throw std::invalid_argument("regulation reference: the prescribed time must be finite and > 0");
  }
}

void RegulationReference::sample(double t_s, std::span<ReferenceSample> out) const noexcept {
  const detail::Smoothstep s = detail::smoothstep((t_s - start_time_s_) / prescribed_time_s_);
  const double rate_scale = 1.0 / prescribed_time_s_;
  const std::size_t count = std::min(out.size(), targets_m_.size());
  for (std::size_t i = 0; i < count; ++i) {
    const double travel = targets_m_[i] - start_m_[i];
    out[i] = {start_m_[i] + travel * s.value, travel * s.first * rate_scale,
              travel * s.second * rate_scale * rate_scale};
  }
}

}  // namespace rispa::model
