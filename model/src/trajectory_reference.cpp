#include <algorithm>

#include "rispa/model/reference.hpp"
#include "rispa/model/text_file.hpp"
#include "trajectory_rows.hpp"

namespace rispa::model {
namespace {

// Fritsch–Carlson slopes of every row (zero at the ends).
std::vector<double> monotone_slopes(const std::vector<double>& t, const std::vector<double>& y,
                                    std::size_t columns) {
  const std::size_t rows = t.size();
  std::vector<double> slopes(y.size(), 0.0);
  for (std::size_t k = 1; k + 1 < rows; ++k) {
    const double h0 = t[k] - t[k - 1];
    const double h1 = t[k + 1] - t[k];
    for (std::size_t i = 0; i < columns; ++i) {
      const double d0 = (y[k * columns + i] - y[(k - 1) * columns + i]) / h0;
      const double d1 = (y[(k + 1) * columns + i] - y[k * columns + i]) / h1;
      slopes[k * columns + i] = trajectory::monotone_slope(h0, h1, d0, d1);
    }
  }
  return slopes;
}

}  // namespace

// Messages name the line and the column, never what the file holds there: the daemon may be asked to
// load any file it can read (a socket request naming /etc/shadow must not learn its first field).
TrajectoryReference TrajectoryReference::load(const std::string& path, std::span<const double> stroke_m,
                                              const FileLimits& limits) {
  try {
    return read(path, stroke_m, limits);
  } catch (const FileError& error) {
    throw TrajectoryError(error.what());
  }
}

TrajectoryReference TrajectoryReference::read(const std::string& path, std::span<const double> stroke_m,
                                              const FileLimits& limits) {
  const std::size_t hcs_count = stroke_m.size();
  LineReader in(path, limits);
  trajectory::RowReader rows(in, stroke_m);
  std::vector<double> times;
  std::vector<double> values;
  std::vector<double> z_m(hcs_count);
  double t_s = 0.0;
  while (rows.next(t_s, z_m)) {
    times.push_back(t_s);
    values.insert(values.end(), z_m.begin(), z_m.end());
  }
  return {hcs_count, std::move(times), std::move(values)};
}

TrajectoryReference::TrajectoryReference(std::size_t hcs_count, std::vector<double> times_s,
                                         std::vector<double> values_m)
    : hcs_count_(hcs_count),
      times_s_(std::move(times_s)),
      values_m_(std::move(values_m)),
      slopes_m_s_(monotone_slopes(times_s_, values_m_, hcs_count)) {}

void TrajectoryReference::sample(double t_s, std::span<ReferenceSample> out) const noexcept {
  const std::size_t count = std::min(out.size(), hcs_count_);
  const std::size_t rows = times_s_.size();
  const auto hold = [&](std::size_t row) {
    for (std::size_t i = 0; i < count; ++i) out[i] = {values_m_[row * hcs_count_ + i], 0.0, 0.0};
  };
  if (!(t_s > times_s_.front())) return hold(0);
  if (!(t_s < times_s_.back())) return hold(rows - 1);
  const auto next = std::upper_bound(times_s_.begin(), times_s_.end(), t_s);
  const auto k = static_cast<std::size_t>(next - times_s_.begin()) - 1;
  const double h = times_s_[k + 1] - times_s_[k];
  for (std::size_t i = 0; i < count; ++i) {
    out[i] = trajectory::hermite(t_s, times_s_[k], h, values_m_[k * hcs_count_ + i],
                                 values_m_[(k + 1) * hcs_count_ + i], slopes_m_s_[k * hcs_count_ + i],
                                 slopes_m_s_[(k + 1) * hcs_count_ + i]);
  }
}

}  // namespace rispa::model
