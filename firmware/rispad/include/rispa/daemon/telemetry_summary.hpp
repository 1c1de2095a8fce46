#pragma once
// The per-phase summary of a run, computed on the telemetry writer's thread from the records it
// writes (so a recomputation from the CSV file gives the same figures), read by the main thread for
// the log and `<telemetry>.summary.json`. A phase's summary closes when the `phase` of the records
// changes; the run's covers every record.
//
//   error       meas_i - ref_i of every HCS in the records with valve_enable = 1 (actuated)
//   rmse_mm     sqrt(mean of error^2), max_abs_error_mm: max |error| (null without actuated records)
//   saturated_s records in which some HCS's command is at its p_max, x the record interval
//   faults      records in which a fault bit not set in the record before appears (trips)
//   overruns    records with latency_us + exec_us above the period; missed_periods: the sum of `missed`

#include <cstddef>
#include <cstdint>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rispa/daemon/telemetry_record.hpp"

namespace rispa::daemon {

struct SummaryStats {
  uint16_t phase = 0;
  std::string name;
  double start_t_s = 0.0;
  double end_t_s = 0.0;
  uint64_t records = 0;
  uint64_t actuated_records = 0;
  double error_sq_sum = 0.0;
  double max_abs_error_mm = 0.0;
  uint64_t saturated_records = 0;
  uint64_t faults = 0;
  uint64_t overruns = 0;
  uint64_t missed_periods = 0;
};

class TelemetrySummary {
 public:
  // `record_interval_s`: the loop period x telemetry decimation.
  TelemetrySummary(std::size_t hcs_count, std::vector<double> p_max_kpa, int64_t period_ns,
                   double record_interval_s);

  // Names of the protocol phases (index 0 is phase 1), set when a protocol starts.
  void set_phase_names(std::vector<std::string> names);
  // Writer thread: one record as written.
  void add(const TelemetryRecord& record);
  // After the writer stopped: closes the phase open at the end.
  void finish();

  // Log lines of the phases closed since the last call (main thread).
  [[nodiscard]] std::vector<std::string> take_log_lines();
  // The run's line, for the end of the run.
  [[nodiscard]] std::string run_line() const;
  [[nodiscard]] nlohmann::json to_json() const;

 private:
  void add_to(SummaryStats& stats, const TelemetryRecord& record) const;
  void close_phase();
  [[nodiscard]] std::string line(const SummaryStats& stats) const;
  [[nodiscard]] nlohmann::json json(const SummaryStats& stats) const;

  std::size_t hcs_count_;
  std::vector<double> p_max_kpa_;
  int64_t period_ns_;
  double record_interval_s_;
  mutable std::mutex mutex_;
  std::vector<std::string> names_;
  std::vector<SummaryStats> phases_;  // closed protocol phases
  std::size_t logged_ = 0;            // phases_ already given to take_log_lines()
  SummaryStats open_;                 // the segment of records of one `phase` value being summed
  bool open_started_ = false;
  SummaryStats run_;
  FaultMask last_faults_ = 0;
};

}  // namespace rispa::daemon
