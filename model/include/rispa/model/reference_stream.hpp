#pragma once
// A reference read forward in time: what a plan builder samples a long program through, so that a trajectory
// file of any length is never held in memory whole (Reference, reference.hpp, is the random-access kind).

#include <cstddef>
#include <deque>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "rispa/model/reference.hpp"
#include "rispa/model/text_file.hpp"

namespace rispa::model {

class ReferenceStream {
 public:
  virtual ~ReferenceStream() = default;
  [[nodiscard]] virtual std::size_t hcs_count() const noexcept = 0;
  // Time after which the reference holds still (finite).
  [[nodiscard]] virtual double duration_s() const noexcept = 0;
  // The reference at t_s, t_s never smaller than at the call before. Throws TrajectoryError ("FILE:LINE:
  // problem", or "FILE: problem") when the input no longer reads as it did when it was checked.
  virtual void sample(double t_s, std::span<ReferenceSample> out) = 0;
};

namespace trajectory {
class RowReader;
}

// A trajectory file (the format and rules of TrajectoryReference) streamed: open() checks the whole file in
// one pass of bounded memory, so a bad line anywhere is refused with its file and line before anything moves;
// sample() then reads the rows as it needs them, keeping four (the interpolation's neighbours), and fails if
// the file changed in place since it was checked (size or modification time), ends early or reads
// differently. A file replaced by another (a rename over it) is not a change: the open file still reads as
// checked.
class TrajectoryStream final : public ReferenceStream {
 public:
  // Throws TrajectoryError like TrajectoryReference::load. `limits` bound the checking pass and each burst of
  // reads of sample().
  [[nodiscard]] static std::unique_ptr<TrajectoryStream> open(const std::string& path,
                                                              std::span<const double> stroke_m,
                                                              const FileLimits& limits = {});
  ~TrajectoryStream() override;
  TrajectoryStream(const TrajectoryStream&) = delete;
  TrajectoryStream& operator=(const TrajectoryStream&) = delete;
  TrajectoryStream(TrajectoryStream&&) = delete;
  TrajectoryStream& operator=(TrajectoryStream&&) = delete;

  [[nodiscard]] std::size_t hcs_count() const noexcept override { return stroke_m_.size(); }
  [[nodiscard]] double duration_s() const noexcept override { return last_t_s_; }
  void sample(double t_s, std::span<ReferenceSample> out) override;
  // The data rows of the file.
  [[nodiscard]] std::size_t rows() const noexcept { return rows_; }

 private:
  TrajectoryStream(std::span<const double> stroke_m, const std::string& path, const FileLimits& limits);
  void interpolate(double t_s, std::span<ReferenceSample> out);  // sample(), throwing FileError
  void read_row();  // appends the next row of the file to the window
  // The slope at window row j of HCS i.
  [[nodiscard]] double slope(std::size_t j, std::size_t i) const noexcept;
  static void hold(const std::vector<double>& z_m, std::span<ReferenceSample> out) noexcept;

  std::vector<double> stroke_m_;
  std::size_t rows_ = 0;
  double first_t_s_ = 0.0, last_t_s_ = 0.0;
  std::vector<double> first_z_m_, last_z_m_;
  std::unique_ptr<LineReader> reader_;
  std::unique_ptr<trajectory::RowReader> row_reader_;
  // The window: rows [front_row_, front_row_ + times_.size()) of the file, z row-major.
  std::size_t front_row_ = 0;
  std::size_t rows_read_ = 0;
  std::deque<double> times_s_;
  std::deque<double> z_m_;
  std::vector<double> row_z_m_;
};

}  // namespace rispa::model
