#pragma once
// Shared by the regular and the irregular peristalsis (peristalsis_reference.cpp).

#include <cstddef>
#include <vector>

#include "rispa/model/reference.hpp"

namespace rispa::model::detail {

// φ_i of each HCS for the settings' pattern.
std::vector<double> wave_phases(std::size_t hcs_count, const PeristalsisSettings& settings);
// Throws std::invalid_argument for settings no wave can have.
void check_wave(const PeristalsisSettings& settings);

}  // namespace rispa::model::detail
