#pragma once
// The socket command "calibrate" (rispactl calibrate sensors): what a sensor calibration asks the daemon.
//   {"cmd":"calibrate","action":"info"}
//       -> HCS count, backend, the configuration's path, the model's strokes, the [limits] stroke range the
//          written table must cover, each sensor's full-scale counts, whether the rig holds gauge blocks
//          itself (simulation).
//   {"cmd":"calibrate","action":"sample","samples":50,"settle_s":0.3,"hold_mm":[...]}
//       -> {"counts":[[...] per HCS]}: the raw counts of `samples` consecutive loop periods (10 … 1000),
//          taken after `settle_s` (0 … 10 s). hold_mm (simulation only; one value for all HCS or one per
//          HCS, in [0, the HCS's stroke]) first has the plant hold each HCS there, released afterwards.
// Refused unless the daemon is idle with no fault latched, before and during the collection. The
// collection runs on the server's worker thread; the control thread only copies the counts
// (calibration_sampling.hpp).

#include <nlohmann/json.hpp>

#include "rispa/daemon/calibration_sampling.hpp"
#include "rispa/daemon/configuration.hpp"
#include "rispa/daemon/published_status.hpp"
#include "rispa/service/command_server.hpp"

namespace rispa::daemon {

struct CalibrationSampling {
  CountSampler* sampler = nullptr;   // null: the command is refused
  SimHoldRequests* holds = nullptr;  // null on the board
};

service::CommandResult calibrate_command(const nlohmann::json& request, const CalibrationSampling& sampling,
                                         const Configuration& configuration, const PublishedStatus& status);

}  // namespace rispa::daemon
