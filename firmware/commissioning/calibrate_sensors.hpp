#pragma once
// `rispactl calibrate sensors`: the guided sensor calibration against a running rispad (firmware/rispad/
// README.md, "Commissioning"). For each gauge position (--points) every HCS's raw counts are collected
// ("calibrate" socket command): on the simulated rig the plant holds the HCS there; on the board the
// operator places a gauge block of that thickness in every HCS when asked (or, non-interactive, a script
// has placed them). A point whose noise or drift is too high is rejected (interactive: measured again on
// request), the rest must fall monotonically; the fitted curve's residual is reported per point, and
// calibration.toml is written next to the daemon's configuration and included from it (the
// configuration's own tables, if any, give way to it), or with --output only that file is written.

#include <cstddef>
#include <functional>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sensor_calibration.hpp"

namespace rispa::commissioning {

struct CalibrateSensorsOptions {
  std::vector<double> points_mm;  // empty: 11 evenly over [0, the shortest stroke]
  std::size_t samples = 50;       // per point and HCS (1 s at 50 Hz)
  double settle_s = 0.3;          // before collecting, after the gauge is in place
  bool interactive = true;        // on the board: prompt for every gauge block and wait for Enter
  std::string output;             // only write this file (no configuration edit); default: calibration.toml
                                  // beside the configuration, which then includes it
  PointThresholds thresholds;
};

using Requester = std::function<nlohmann::json(const nlohmann::json&)>;

// Returns the exit status: 0 written, 1 refused / rejected / failed (nothing written). Reports on `out`,
// reads the operator's answers from `in`.
int calibrate_sensors(const Requester& request, const CalibrateSensorsOptions& options, std::istream& in,
                      std::ostream& out);

}  // namespace rispa::commissioning
