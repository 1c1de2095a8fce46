#include "rispa/model/stroke.hpp"

#include <sstream>

namespace rispa::model {

bool within_stroke(double z_m, double stroke_m) noexcept {
  return z_m >= 0.0 && z_m <= stroke_m * (1.0 + 1e-12);
}

std::string outside_stroke_message(double z_m, double stroke_m) {
  std::ostringstream text;
  text << z_m * 1e3 << " mm is " << (z_m < 0.0 ? "below" : "beyond") << " the stroke (0.." << stroke_m * 1e3
       << " mm)";
  return text.str();
}

}  // namespace rispa::model
