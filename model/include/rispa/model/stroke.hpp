#pragma once
// The one rule every reference obeys, whatever produces it (regulation targets, peristalsis waves, presets,
// trajectory files, streamed set-points): each HCS's position z lies in [0, stroke] of that HCS's model. A
// reference beyond the stroke cannot be reached (the bellows saturate first) and the envelope guard, set a
// little past the stroke, would never see it: the controller would hold p_max for ever.

#include <string>

namespace rispa::model {

// True when 0 <= z_m <= stroke_m, with a relative tolerance of 1e-12 above: a value given in mm that reaches
// the stroke exactly must pass (18 mm * 1e-3 is one ulp above the double 0.018). NaN is outside.
[[nodiscard]] bool within_stroke(double z_m, double stroke_m) noexcept;

// "100 mm is beyond the stroke (0..20 mm)" (or "... is below the stroke ..." for a negative z): for a value
// that is not within_stroke(), in millimetres, to follow the name of what gave the value.
[[nodiscard]] std::string outside_stroke_message(double z_m, double stroke_m);

}  // namespace rispa::model
