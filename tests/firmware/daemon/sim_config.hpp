#pragma once
// The simulated rig the rispad process tests start from: config/sim.toml, a ring of five HCS.

#include <cstddef>
#include <string>

namespace rispa::testing {

inline const std::string kSimConfig = std::string(RISPA_SOURCE_DIR) + "/config/sim.toml";
inline constexpr std::size_t kHcs = 5;  // config/sim.toml has five [[sensor]] sections, one per HCS

}  // namespace rispa::testing
