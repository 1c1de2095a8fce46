#pragma once
// The rows of a trajectory CSV (`t,z1,...,zN`, seconds and millimetres), read and checked one at a time: what
// TrajectoryReference::load (whole file in memory) and TrajectoryStream (one bounded pass, then read as
// needed) share, so both refuse a file with the same message. Also the interpolation both use.

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "rispa/model/reference.hpp"
#include "rispa/model/text_file.hpp"

namespace rispa::model::trajectory {

class RowReader {
 public:
  // `in` and `stroke_m` (one stroke per HCS) outlive the reader.
  RowReader(LineReader& in, std::span<const double> stroke_m);
  // The next data row: its time and one z per HCS (m, clamped to the stroke). False at the end of the file,
  // or throws FileError "FILE:LINE: problem" (never quoting the file). A file without any data row fails
  // here.
  bool next(double& t_s, std::span<double> z_m);

 private:
  LineReader* in_;
  std::span<const double> stroke_m_;
  std::string text_;
  std::vector<std::string_view> fields_;
  bool first_content_ = true;
  bool any_row_ = false;
  double last_t_s_ = 0.0;
};

// Fritsch–Carlson slope at a row from its neighbours' secants: zero where the data turn, else a weighted
// harmonic mean, which keeps every interval monotone and inside its end values.
[[nodiscard]] double monotone_slope(double h0, double h1, double d0, double d1) noexcept;

// The cubic Hermite interpolant of one interval [t0, t0 + h] with end values y0, y1 and slopes s0, s1, at t.
[[nodiscard]] ReferenceSample hermite(double t_s, double t0_s, double h_s, double y0, double y1, double s0,
                                      double s1) noexcept;

}  // namespace rispa::model::trajectory
