#include "rispa/daemon/telemetry_record.hpp"

#include <array>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <memory>

#include "rispa/daemon/marker_book.hpp"
#include "rispa/daemon/telemetry_summary.hpp"

namespace rispa::daemon {
namespace {

void append_number(std::string& line, double value, const char* format) {
  std::array<char, 32> buffer{};
  const int n = std::snprintf(buffer.data(), buffer.size(), format, value);
  line.push_back(',');
  line.append(buffer.data(), static_cast<std::size_t>(n > 0 ? n : 0));
}

void append_columns(std::string& header, const char* prefix, std::size_t n) {
  for (std::size_t i = 1; i <= n; ++i) header += std::string(",") + prefix + std::to_string(i);
}

}  // namespace

service::CsvFormat<TelemetryRecord> telemetry_csv_format(std::size_t hcs_count, bool with_truth,
                                                         TelemetryExtras extras) {
  service::CsvFormat<TelemetryRecord> format;
  format.header = "t,state";
  append_columns(format.header, "ref", hcs_count);
  append_columns(format.header, "ref_requested", hcs_count);
  append_columns(format.header, "meas", hcs_count);
  append_columns(format.header, "est", hcs_count);
  if (with_truth) append_columns(format.header, "true", hcs_count);
  append_columns(format.header, "cmd", hcs_count);
  append_columns(format.header, "p", hcs_count);
  append_columns(format.header, "sat", hcs_count);
  format.header +=
      ",faults,valve_enable,latency_us,exec_us,missed,can_state,can_tec,can_rec,can_enobufs,program_t,phase,"
      "marker";
  if (extras.summary != nullptr)
    format.observe = [summary = extras.summary](const TelemetryRecord& r) { summary->add(r); };
  // The writer thread's own: the last marker printed.
  auto marker_printed = std::make_shared<uint64_t>(0);
  format.line = [hcs_count, with_truth, extras, marker_printed](const TelemetryRecord& r, std::string& line) {
    std::array<char, 32> t{};
    std::snprintf(t.data(), t.size(), "%.4f", r.t_s);
    line += t.data();
    line += ',';
    line += to_string(r.state);
    const auto columns = [&](const std::array<double, kMaxHcs>& values, const char* format_spec) {
      for (std::size_t i = 0; i < hcs_count; ++i) append_number(line, values[i], format_spec);
    };
    columns(r.reference_mm, "%.5f");
    columns(r.requested_mm, "%.5f");
    columns(r.measured_mm, "%.5f");
    columns(r.estimate_mm, "%.5f");
    if (with_truth) columns(r.true_mm, "%.5f");
    columns(r.command_kpa, "%.4f");
    columns(r.pressure_kpa, "%.4f");
    columns(r.saturated_s, "%.2f");
    std::array<char, 224> tail{};
    std::snprintf(tail.data(), tail.size(), ",%s,%d,%.3f,%.3f,%" PRIu64 ",%s,%u,%u,%" PRIu64 ",%.4f",
                  describe_faults(r.faults).c_str(), r.valve_enable ? 1 : 0,
                  static_cast<double>(r.latency_ns) * 1e-3, static_cast<double>(r.exec_ns) * 1e-3,
                  r.missed_periods, std::string(drivers::to_string(r.can_state)).c_str(),
                  unsigned{r.can_tx_errors}, unsigned{r.can_rx_errors}, r.can_tx_enobufs, r.program_t_s);
    line += tail.data();
    line += ',';
    line += std::to_string(r.phase);
    line += ',';
    if (r.marker > *marker_printed) {
      if (extras.markers != nullptr) line += extras.markers->take(*marker_printed, r.marker);
      *marker_printed = r.marker;
    }
  };
  return format;
}

service::CsvFormat<TelemetryRecord> telemetry_file_format(const Configuration& configuration, bool with_truth,
                                                          TelemetryExtras extras, std::string preamble) {
  const TelemetryConfig& settings = configuration.daemon.telemetry;
  service::CsvFormat<TelemetryRecord> format =
      telemetry_csv_format(configuration.hcs_count(), with_truth, extras);
  format.preamble = std::move(preamble);
  format.every = static_cast<uint64_t>(settings.every);
  format.rotate_bytes = static_cast<uint64_t>(settings.rotate_mib) << 20;
  // rotate_s in rows: loop time, so virtual-time runs rotate at the same simulated times as real ones.
  const double row_interval_s =
      static_cast<double>(configuration.daemon.loop.period_ns) * 1e-9 * settings.every;
  format.rotate_rows = settings.rotate_s > 0.0
                           ? static_cast<uint64_t>(std::ceil(settings.rotate_s / row_interval_s - 1e-9))
                           : 0;
  format.zstd = settings.zstd;
  return format;
}

}  // namespace rispa::daemon
