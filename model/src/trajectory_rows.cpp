#include "trajectory_rows.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <optional>
#include <sstream>
#include <string_view>

#include "rispa/model/stroke.hpp"

namespace rispa::model::trajectory {
namespace {

// Times are seconds from the program start: up to about 115 days, in steps of at least 1 ms.
constexpr double kMaxTrajectoryTimeS = 1e7;
constexpr double kMinTrajectoryStepS = 1e-3;

std::string_view trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  return text.substr(first, text.find_last_not_of(" \t\r") - first + 1);
}

// The i-th comma-separated field of `line` is fields[i]; returns the field count (at most fields.size()
// kept).
std::size_t split_fields(std::string_view line, std::vector<std::string_view>& fields) {
  fields.clear();
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = line.find(',', begin);
    fields.push_back(trim(line.substr(begin, comma == std::string_view::npos ? comma : comma - begin)));
    if (comma == std::string_view::npos) return fields.size();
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

}  // namespace

RowReader::RowReader(LineReader& in, std::span<const double> stroke_m) : in_(&in), stroke_m_(stroke_m) {}

bool RowReader::next(double& t_s, std::span<double> z_m) {
  const std::size_t columns = stroke_m_.size() + 1;
  const auto describe_columns = [columns](std::size_t got) {
    return "expected " + std::to_string(columns) + " columns (t,z1,...,z" + std::to_string(columns - 1) +
           "), got " + std::to_string(got);
  };
  std::vector<std::string_view>& fields = fields_;
  while (in_->next(text_)) {
    std::string_view content = trim(text_);
    // A UTF-8 byte-order mark (spreadsheets write one) would make a first data row look like a
    // header and drop it silently.
    if (in_->line_number() == 1 && content.starts_with("\xEF\xBB\xBF")) content = trim(content.substr(3));
    if (content.empty() || content.front() == '#') continue;
    const std::size_t count = split_fields(content, fields);
    const bool header = first_content_ && !parse_number(fields.front());
    first_content_ = false;
    if (count < columns) in_->fail("missing columns: " + describe_columns(count));
    if (count > columns) in_->fail("extra columns: " + describe_columns(count));
    if (header) continue;
    for (std::size_t c = 0; c < columns; ++c) {
      const std::optional<double> value = parse_number(fields[c]);
      if (!value) in_->fail(column_name(c) + ": not a number");
      if (!std::isfinite(*value)) in_->fail(column_name(c) + ": not finite");
      if (c == 0) {
        if (!(*value >= 0.0 && *value <= kMaxTrajectoryTimeS)) in_->fail("t: outside [0, 1e7] s");
        if (any_row_ && !(*value > last_t_s_)) in_->fail("t: the time does not increase");
        // A finer step than any loop period only makes the spline's slopes (dz/h) overflow.
        if (any_row_ && *value - last_t_s_ < kMinTrajectoryStepS) in_->fail("t: step below 1 ms");
        t_s = *value;
        continue;
      }
      // Clamped after the check: within_stroke() lets a value in mm that reaches the stroke exactly pass.
      const double column_stroke_m = stroke_m_[c - 1];
      if (!within_stroke(*value * 1e-3, column_stroke_m)) {
        // The value itself is not quoted: the file's contents never reach the reply.
        std::ostringstream range;
        range << "[0, " << column_stroke_m * 1e3 << "] mm";
        in_->fail(column_name(c) + ": outside the stroke " + range.str());
      }
      z_m[c - 1] = std::min(*value * 1e-3, column_stroke_m);
    }
    any_row_ = true;
    last_t_s_ = t_s;
    return true;
  }
  if (!any_row_) in_->fail("no data rows");
  return false;
}

double monotone_slope(double h0, double h1, double d0, double d1) noexcept {
  if (d0 * d1 <= 0.0) return 0.0;
  const double w0 = 2.0 * h1 + h0;
  const double w1 = h1 + 2.0 * h0;
  return (w0 + w1) / (w0 / d0 + w1 / d1);
}

ReferenceSample hermite(double t_s, double t0_s, double h, double y0, double y1, double s0,
                        double s1) noexcept {
  const double u = (t_s - t0_s) / h;
  const double u2 = u * u;
  const double u3 = u2 * u;
  // Cubic Hermite basis for the values y0, y1 and the scaled slopes h·d0, h·d1, and its u-derivatives.
  const std::array<double, 4> b{2 * u3 - 3 * u2 + 1, u3 - 2 * u2 + u, -2 * u3 + 3 * u2, u3 - u2};
  const std::array<double, 4> db{6 * u2 - 6 * u, 3 * u2 - 4 * u + 1, -6 * u2 + 6 * u, 3 * u2 - 2 * u};
  const std::array<double, 4> ddb{12 * u - 6, 6 * u - 4, -12 * u + 6, 6 * u - 2};
  const std::array<double, 4> c{y0, h * s0, y1, h * s1};
  double z = 0.0;
  double dz = 0.0;
  double ddz = 0.0;
  for (std::size_t j = 0; j < 4; ++j) {
    z += b[j] * c[j];
    dz += db[j] * c[j];
    ddz += ddb[j] * c[j];
  }
  return {z, dz / h, ddz / (h * h)};
}

}  // namespace rispa::model::trajectory
