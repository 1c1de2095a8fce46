#include <algorithm>

#include "rispa/model/reference_stream.hpp"
#include "trajectory_rows.hpp"

namespace rispa::model {

std::unique_ptr<TrajectoryStream> TrajectoryStream::open(const std::string& path,
                                                         std::span<const double> stroke_m,
                                                         const FileLimits& limits) {
  try {
    return std::unique_ptr<TrajectoryStream>(new TrajectoryStream(stroke_m, path, limits));
  } catch (const FileError& error) {
    throw TrajectoryError(error.what());
  }
}

TrajectoryStream::TrajectoryStream(std::span<const double> stroke_m, const std::string& path,
                                   const FileLimits& limits)
    : stroke_m_(stroke_m.begin(), stroke_m.end()), row_z_m_(stroke_m.size()) {
  FileIdentity checked;
  {
    LineReader check(path, limits);
    trajectory::RowReader rows(check, stroke_m_);
    double t_s = 0.0;
    while (rows.next(t_s, row_z_m_)) {
      if (rows_ == 0) {
        first_t_s_ = t_s;
        first_z_m_ = row_z_m_;
      }
      last_t_s_ = t_s;
      ++rows_;
    }
    last_z_m_ = row_z_m_;
    checked = check.identity();
  }
  reader_ = std::make_unique<LineReader>(path, limits);
  if (!(reader_->identity() == checked)) reader_->fail("the file changed while it was checked");
  reader_->expect(checked);
  row_reader_ = std::make_unique<trajectory::RowReader>(*reader_, stroke_m_);
}

TrajectoryStream::~TrajectoryStream() = default;

void TrajectoryStream::read_row() {
  double t_s = 0.0;
  if (!row_reader_->next(t_s, row_z_m_)) reader_->fail("the file ended before its checked end");
  ++rows_read_;
  if (rows_read_ > rows_ || (rows_read_ == rows_ && t_s != last_t_s_)) {
    reader_->fail("the file changed since it was checked");
  }
  times_s_.push_back(t_s);
  z_m_.insert(z_m_.end(), row_z_m_.begin(), row_z_m_.end());
}

double TrajectoryStream::slope(std::size_t j, std::size_t i) const noexcept {
  const std::size_t row = front_row_ + j;
  if (row == 0 || row + 1 >= rows_ || j == 0 || j + 1 >= times_s_.size()) return 0.0;
  const std::size_t n = stroke_m_.size();
  const double h0 = times_s_[j] - times_s_[j - 1];
  const double h1 = times_s_[j + 1] - times_s_[j];
  const double d0 = (z_m_[j * n + i] - z_m_[(j - 1) * n + i]) / h0;
  const double d1 = (z_m_[(j + 1) * n + i] - z_m_[j * n + i]) / h1;
  return trajectory::monotone_slope(h0, h1, d0, d1);
}

void TrajectoryStream::hold(const std::vector<double>& z_m, std::span<ReferenceSample> out) noexcept {
  for (std::size_t i = 0; i < std::min(out.size(), z_m.size()); ++i) out[i] = {z_m[i], 0.0, 0.0};
}

void TrajectoryStream::sample(double t_s, std::span<ReferenceSample> out) {
  try {
    interpolate(t_s, out);
  } catch (const FileError& error) {
    throw TrajectoryError(error.what());
  }
}

void TrajectoryStream::interpolate(double t_s, std::span<ReferenceSample> out) {
  if (!(t_s > first_t_s_)) return hold(first_z_m_, out);
  if (!(t_s < last_t_s_)) return hold(last_z_m_, out);
  const std::size_t n = stroke_m_.size();
  reader_->restart_clock();
  std::size_t k = 0;  // the window's last row at or before t_s
  for (;;) {
    // A row is needed while the one two after it is not yet passed (it is the neighbour of the slope at k).
    while (times_s_.size() >= 3 && times_s_[2] <= t_s) {
      times_s_.pop_front();
      z_m_.erase(z_m_.begin(), z_m_.begin() + static_cast<std::ptrdiff_t>(n));
      ++front_row_;
    }
    k = 0;
    while (k + 1 < times_s_.size() && times_s_[k + 1] <= t_s) ++k;
    const bool have_next = k + 1 < times_s_.size();
    const bool have_after = k + 2 < times_s_.size() || front_row_ + k + 2 >= rows_;
    if (!times_s_.empty() && have_next && have_after) break;
    read_row();
  }
  if (t_s < times_s_.front()) {  // never: t_s does not decrease (held at the window's first row)
    for (std::size_t i = 0; i < std::min(out.size(), n); ++i) out[i] = {z_m_[i], 0.0, 0.0};
    return;
  }
  const double h = times_s_[k + 1] - times_s_[k];
  for (std::size_t i = 0; i < std::min(out.size(), n); ++i) {
    out[i] = trajectory::hermite(t_s, times_s_[k], h, z_m_[k * n + i], z_m_[(k + 1) * n + i], slope(k, i),
                                 slope(k + 1, i));
  }
}

}  // namespace rispa::model
