#pragma once
// What an identification reports (README.md, "Identifying the model"): the identified-model file
// the daemon's configuration includes, and the report as text and as JSON.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rispa/control/identification.hpp"

namespace rispa::control {

// One HCS's fit with its 1-based index and the record's span in telemetry time.
struct IdentifiedHcs {
  std::size_t index = 1;
  double from_s = 0.0;
  double to_s = 0.0;
  HcsIdentification fit;
};

// The identified-model file: an auto-generated header (date, source, each HCS's fit quality and which
// parameters were kept from the previous model) and one [[model.hcs]] table per HCS with index, mass_kg,
// stiffness_n_per_m, damping_n_s_per_m and regulator_lag_s. Only for fits that are all ok().
[[nodiscard]] std::string identified_model_toml(const std::vector<IdentifiedHcs>& fits,
                                                const std::string& source, const std::string& utc_date);

// One block per HCS: each parameter with its uncertainty and its previous value, the fit's residual RMS, R²
// and samples; or why the fit is not usable.
[[nodiscard]] std::string identification_text(const std::vector<IdentifiedHcs>& fits);
[[nodiscard]] nlohmann::json identification_json(const std::vector<IdentifiedHcs>& fits,
                                                 const std::string& source);

// The current time as ISO 8601 UTC ("2026-12-17T00:30:00Z").
[[nodiscard]] std::string utc_now();

}  // namespace rispa::control
