#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

#include "rispa/model/reference.hpp"
#include "rispa/model/stroke.hpp"
#include "rispa/model/text_file.hpp"

namespace rispa::model {
namespace {

// Times are seconds from the program start: up to about 115 days, in steps of at least 1 ms.
constexpr double kMaxTrajectoryTimeS = 1e7;
constexpr double kMinTrajectoryStepS = 1e-3;

std::string_view trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  return text.substr(first, text.find_last_not_of(" \t\r") - first + 1);
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = line.find(',', begin);
    fields.push_back(trim(line.substr(begin, comma == std::string_view::npos ? comma : comma - begin)));
    if (comma == std::string_view::npos) return fields;
    begin = comma + 1;
  }
}

// The whole field must be a number (from_chars also accepts "nan" and "inf": checked by the caller).
std::optional<double> parse_number(std::string_view field) {
  double value = 0.0;
  const char* end = field.data() + field.size();
  const auto result = std::from_chars(field.data(), end, value);
  if (field.empty() || result.ec != std::errc{} || result.ptr != end) return std::nullopt;
  return value;
}

std::string column_name(std::size_t column) { return column == 0 ? "t" : "z" + std::to_string(column); }

// Fritsch–Carlson slopes: zero where the data turn or at the ends, else a weighted harmonic mean of the
// neighbouring secants, which keeps every interval monotone and inside its end values.
std::vector<double> monotone_slopes(const std::vector<double>& t, const std::vector<double>& y, std::size_t columns) {
  const std::size_t rows = t.size();
  std::vector<double> slopes(y.size(), 0.0);
  for (std::size_t k = 1; k + 1 < rows; ++k) {
    const double h0 = t[k] - t[k - 1];
    const double h1 = t[k + 1] - t[k];
    for (std::size_t i = 0; i < columns; ++i) {
      const double d0 = (y[k * columns + i] - y[(k - 1) * columns + i]) / h0;
      const double d1 = (y[(k + 1) * columns + i] - y[k * columns + i]) / h1;
      if (d0 * d1 <= 0.0) continue;
      const double w0 = 2.0 * h1 + h0;
      const double w1 = h1 + 2.0 * h0;
      slopes[k * columns + i] = (w0 + w1) / (w0 / d0 + w1 / d1);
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
  const std::size_t columns = hcs_count + 1;
  const auto describe_columns = [columns](std::size_t got) {
    return "expected " + std::to_string(columns) + " columns (t,z1,...,z" + std::to_string(columns - 1) + "), got " +
           std::to_string(got);
  };

  std::vector<double> times;
  std::vector<double> values;
  std::string text;
  bool first_content = true;
  while (in.next(text)) {
    std::string_view content = trim(text);
    // A UTF-8 byte-order mark (spreadsheets write one) would make a first data row look like a
    // header and drop it silently.
    if (in.line_number() == 1 && content.starts_with("\xEF\xBB\xBF")) content = trim(content.substr(3));
    if (content.empty() || content.front() == '#') continue;
    const std::vector<std::string_view> fields = split_fields(content);
    const bool header = first_content && !parse_number(fields.front());
    first_content = false;
    if (fields.size() < columns) in.fail("missing columns: " + describe_columns(fields.size()));
    if (fields.size() > columns) in.fail("extra columns: " + describe_columns(fields.size()));
    if (header) continue;
    for (std::size_t c = 0; c < columns; ++c) {
      const std::optional<double> value = parse_number(fields[c]);
      if (!value) in.fail(column_name(c) + ": not a number");
      if (!std::isfinite(*value)) in.fail(column_name(c) + ": not finite");
      if (c == 0) {
        if (!(*value >= 0.0 && *value <= kMaxTrajectoryTimeS)) in.fail("t: outside [0, 1e7] s");
        if (!times.empty() && !(*value > times.back())) in.fail("t: the time does not increase");
        // A finer step than any loop period only makes the spline's slopes (dz/h) overflow.
        if (!times.empty() && *value - times.back() < kMinTrajectoryStepS) in.fail("t: step below 1 ms");
        times.push_back(*value);
        continue;
      }
      // Clamped after the check: within_stroke() lets a value in mm that reaches the stroke exactly pass.
      const double column_stroke_m = stroke_m[c - 1];
      if (!within_stroke(*value * 1e-3, column_stroke_m)) {
        // The value itself is not quoted: the file's contents never reach the reply.
        std::ostringstream range;
        range << "[0, " << column_stroke_m * 1e3 << "] mm";
        in.fail(column_name(c) + ": outside the stroke " + range.str());
      }
      values.push_back(std::min(*value * 1e-3, column_stroke_m));
    }
  }
  if (times.empty()) in.fail("no data rows");
  return TrajectoryReference(hcs_count, std::move(times), std::move(values));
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
  const double u = (t_s - times_s_[k]) / h;
  const double u2 = u * u;
  const double u3 = u2 * u;
  // Cubic Hermite basis for the values y0, y1 and the scaled slopes h·d0, h·d1, and its u-derivatives.
  const double b[4] = {2 * u3 - 3 * u2 + 1, u3 - 2 * u2 + u, -2 * u3 + 3 * u2, u3 - u2};
  const double db[4] = {6 * u2 - 6 * u, 3 * u2 - 4 * u + 1, -6 * u2 + 6 * u, 3 * u2 - 2 * u};
  const double ddb[4] = {12 * u - 6, 6 * u - 4, -12 * u + 6, 6 * u - 2};
  for (std::size_t i = 0; i < count; ++i) {
    const double c[4] = {values_m_[k * hcs_count_ + i], h * slopes_m_s_[k * hcs_count_ + i],
                         values_m_[(k + 1) * hcs_count_ + i], h * slopes_m_s_[(k + 1) * hcs_count_ + i]};
    double z = 0.0;
    double dz = 0.0;
    double ddz = 0.0;
    for (int j = 0; j < 4; ++j) {
      z += b[j] * c[j];
      dz += db[j] * c[j];
      ddz += ddb[j] * c[j];
    }
    out[i] = {z, dz / h, ddz / (h * h)};
  }
}

}  // namespace rispa::model
