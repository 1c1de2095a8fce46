#pragma once
// `rispactl identify`: model identification against a running rispad (README.md, "Identifying the model").
// rispad runs the identify program (each HCS's excitation in turn, the others vented, through its output
// shaper, envelope guard and fault path) and keeps each period's command and measured position; this side
// polls the record ("identify" socket command), fits every HCS with rispa::identification, prints the report
// and writes identified_model.toml beside the configuration (the same writer as `rispa-design identify`),
// which the configuration then includes. A fault, a disarm or a fit that is not usable writes nothing.
//
// The fit runs here, not in rispad: it allocates, iterates (tens of milliseconds per HCS) and ends in writing
// the operator's configuration, none of which belongs in the daemon that holds the valves; here it runs with
// the operator's rights (as the sensor calibration does), and the daemon's part stays a record it copies.

#include <chrono>
#include <iosfwd>
#include <string>

#include "calibrate_sensors.hpp"

namespace rispa::commissioning {

struct IdentifyRigOptions {
  std::string hcs = "all";  // "all" or a 1-based index
  std::string output;       // only write this file (no configuration edit); default: identified_model.toml
                            // beside the configuration, which then includes it
  std::string json;         // also write the report as JSON here
  std::string record;       // also write the record as CSV here (scripts/identification_bode.py reads it)
  // Wall time without a new sample, while rispad says the identification runs, after which rispad counts
  // as stalled: rispactl disarms it and writes nothing (its loop records 50 samples a second in real time).
  std::chrono::milliseconds stalled_after{10000};
};

// Returns the exit status: 0 written, 1 refused / aborted / not identifiable (nothing written).
int identify_rig(const Requester& request, const IdentifyRigOptions& options, std::ostream& out);

}  // namespace rispa::commissioning
