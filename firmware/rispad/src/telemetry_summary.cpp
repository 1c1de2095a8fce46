#include "rispa/daemon/telemetry_summary.hpp"

#include <array>
#include <cmath>
#include <cstdio>

namespace rispa::daemon {
namespace {

double rmse_mm(const SummaryStats& stats, std::size_t hcs_count) {
  return std::sqrt(stats.error_sq_sum / static_cast<double>(stats.actuated_records * hcs_count));
}

}  // namespace

TelemetrySummary::TelemetrySummary(std::size_t hcs_count, std::vector<double> p_max_kpa, int64_t period_ns,
                                   double record_interval_s)
    : hcs_count_(hcs_count),
      p_max_kpa_(std::move(p_max_kpa)),
      period_ns_(period_ns),
      record_interval_s_(record_interval_s) {}

void TelemetrySummary::set_phase_names(std::vector<std::string> names) {
  const std::lock_guard lock(mutex_);
  names_ = std::move(names);
}

void TelemetrySummary::add_to(SummaryStats& stats, const TelemetryRecord& record) const {
  if (stats.records == 0) stats.start_t_s = record.t_s;
  stats.end_t_s = record.t_s;
  ++stats.records;
  if (record.valve_enable) {
    ++stats.actuated_records;
    for (std::size_t i = 0; i < hcs_count_; ++i) {
      const double error_mm = record.measured_mm[i] - record.reference_mm[i];
      stats.error_sq_sum += error_mm * error_mm;
      stats.max_abs_error_mm = std::max(stats.max_abs_error_mm, std::abs(error_mm));
    }
  }
  bool saturated = false;
  for (std::size_t i = 0; i < hcs_count_; ++i)
    saturated = saturated || record.command_kpa[i] >= p_max_kpa_[i];
  if (saturated) ++stats.saturated_records;
  if ((record.faults & ~last_faults_) != 0) ++stats.faults;
  if (record.latency_ns + record.exec_ns > period_ns_) ++stats.overruns;
  stats.missed_periods += record.missed_periods;
}

void TelemetrySummary::close_phase() {
  if (open_started_ && open_.phase != 0) phases_.push_back(open_);
  open_started_ = false;
}

void TelemetrySummary::add(const TelemetryRecord& record) {
  const std::lock_guard lock(mutex_);
  if (!open_started_ || open_.phase != record.phase) {
    close_phase();
    open_ = SummaryStats{};
    open_.phase = record.phase;
    const auto index = static_cast<std::size_t>(record.phase);
    if (index != 0 && index <= names_.size()) open_.name = names_[index - 1];
    open_started_ = true;
  }
  add_to(open_, record);
  add_to(run_, record);
  last_faults_ = record.faults;
}

void TelemetrySummary::finish() {
  const std::lock_guard lock(mutex_);
  close_phase();
}

std::string TelemetrySummary::line(const SummaryStats& stats) const {
  std::array<char, 320> text{};
  const double saturated_s = static_cast<double>(stats.saturated_records) * record_interval_s_;
  const std::string error = stats.actuated_records == 0
                                ? std::string("not actuated")
                                : "RMSE " + std::to_string(rmse_mm(stats, hcs_count_)) + " mm, max |error| " +
                                      std::to_string(stats.max_abs_error_mm) + " mm";
  std::snprintf(
      text.data(), text.size(),
      "t %.2f..%.2f s, %llu records: %s, saturated %.2f s, %llu faults, %llu overruns, %llu missed periods",
      stats.start_t_s, stats.end_t_s, static_cast<unsigned long long>(stats.records), error.c_str(),
      saturated_s, static_cast<unsigned long long>(stats.faults),
      static_cast<unsigned long long>(stats.overruns), static_cast<unsigned long long>(stats.missed_periods));
  return text.data();
}

std::vector<std::string> TelemetrySummary::take_log_lines() {
  const std::lock_guard lock(mutex_);
  std::vector<std::string> lines;
  for (; logged_ < phases_.size(); ++logged_) {
    const SummaryStats& stats = phases_[logged_];
    lines.push_back("summary: phase " + std::to_string(stats.phase) + " '" + stats.name +
                    "': " + line(stats));
  }
  return lines;
}

std::string TelemetrySummary::run_line() const {
  const std::lock_guard lock(mutex_);
  return "summary: run: " + line(run_);
}

nlohmann::json TelemetrySummary::json(const SummaryStats& stats) const {
  nlohmann::json out = {{"start_t_s", stats.start_t_s},
                        {"end_t_s", stats.end_t_s},
                        {"records", stats.records},
                        {"actuated_records", stats.actuated_records},
                        {"rmse_mm", nullptr},
                        {"max_abs_error_mm", nullptr},
                        {"saturated_s", static_cast<double>(stats.saturated_records) * record_interval_s_},
                        {"faults", stats.faults},
                        {"overruns", stats.overruns},
                        {"missed_periods", stats.missed_periods}};
  if (stats.actuated_records > 0) {
    out["rmse_mm"] = rmse_mm(stats, hcs_count_);
    out["max_abs_error_mm"] = stats.max_abs_error_mm;
  }
  return out;
}

nlohmann::json TelemetrySummary::to_json() const {
  const std::lock_guard lock(mutex_);
  nlohmann::json phases = nlohmann::json::array();
  for (const SummaryStats& stats : phases_) {
    nlohmann::json entry = json(stats);
    entry["phase"] = stats.phase;
    entry["name"] = stats.name;
    phases.push_back(std::move(entry));
  }
  return {{"record_interval_s", record_interval_s_}, {"phases", phases}, {"run", json(run_)}};
}

}  // namespace rispa::daemon
