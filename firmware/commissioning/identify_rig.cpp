#include "identify_rig.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "daemon_reply.hpp"
#include "rispa/config/includes.hpp"
#include "rispa/control/identification_report.hpp"

namespace rispa::commissioning {
namespace {

struct Collected {
  std::vector<uint16_t> phase;
  std::vector<double> t_s;  // program time
  std::vector<double> command_kpa;
  std::vector<double> position_mm;
};

std::size_t hcs_choice(const std::string& text, std::size_t hcs_count) {
  if (text == "all") return 0;
  std::size_t index = 0;
  const char* end = text.data() + text.size();
  if (std::from_chars(text.data(), end, index).ptr != end || index < 1 || index > hcs_count)
    throw Refused("--hcs " + text.substr(0, 20) + ": expected all or 1.." + std::to_string(hcs_count));
  return index;
}

control::RadialModel prior_of(const nlohmann::json& hcs) {
  control::RadialModel prior;
  for (const model::HcsParameterMember& member : model::kHcsParameterMembers)
    prior.hcs.*member.field = hcs.at(std::string(member.key)).get<double>();
  prior.regulator_lag_s = prior.hcs.regulator_lag_s;
  return prior;
}

std::string fault_reason(const nlohmann::json& status) {
  std::string text = "a fault";
  if (const auto faults = status.find("faults"); faults != status.end() && !faults->empty())
    text = faults->dump();
  if (const auto reason = status.find("reason"); reason != status.end()) {
    text = reason->value("fault", std::string("fault"));
    if (reason->value("hcs", 0) > 0) text += " on HCS " + std::to_string(reason->value("hcs", 0));
    text += " at t = " + std::to_string(reason->value("t_s", 0.0)) + " s";
  }
  return text;
}

// A real-time loop may miss a period now and then (a gap in the record, filled in by uniform_record); more
// than this share of an HCS's record missing and the fit is not trusted.
constexpr double kMaxFilledShare = 0.02;

// Polls the record until the identify program is over; throws Refused when it did not run to its end.
Collected collect(const Requester& request, double duration_s, double period_s,
                  std::chrono::milliseconds stalled_after, std::ostream& out) {
  Collected record;
  std::size_t reported_pct = 0;
  int ended_polls = 0;
  auto last_sample_at = std::chrono::steady_clock::now();
  const auto recorded_to_s = [&record] { return record.t_s.empty() ? 0.0 : record.t_s.back(); };
  for (;;) {
    const nlohmann::json reply =
        checked(request({{"cmd", "identify"}, {"action", "collect"}, {"from", record.phase.size()}}));
    const nlohmann::json& samples = reply.at("samples");
    for (const auto& p : samples.at("phase")) record.phase.push_back(p.get<uint16_t>());
    for (const auto& t : samples.at("t_s")) record.t_s.push_back(t.get<double>());
    for (const auto& u : samples.at("command_kpa")) record.command_kpa.push_back(u.get<double>());
    for (const auto& r : samples.at("position_mm")) record.position_mm.push_back(r.get<double>());
    const std::string state = reply.value("state", "");
    if (!samples.at("phase").empty()) {
      last_sample_at = std::chrono::steady_clock::now();
    } else if (state == "running" && std::chrono::steady_clock::now() - last_sample_at > stalled_after) {
      (void)request({{"cmd", "disarm"}});
      throw Refused("identification stalled: no sample for " + std::to_string(stalled_after.count()) +
                    " ms (at t = " + std::to_string(recorded_to_s()) + " s of " + std::to_string(duration_s) +
                    " s); rispactl disarmed rispad");
    }
    const bool more_waiting = record.phase.size() < reply.at("collected").get<std::size_t>();
    const auto pct = static_cast<std::size_t>(100.0 * std::min(1.0, recorded_to_s() / duration_s));
    if (pct >= reported_pct + 20) {
      reported_pct = pct - pct % 20;
      out << "  recorded " << reported_pct << " % (" << record.phase.size() << " periods)\n" << std::flush;
    }
    if (state == "safe")
      throw Refused("identification aborted by " + fault_reason(reply) + ": rispad vented the rig");
    // Over without its last samples: polled once more (status and count are published apart) before
    // it counts as stopped.
    ended_polls = state != "running" && !more_waiting ? ended_polls + 1 : 0;
    if (ended_polls == 2) break;
    if (!more_waiting) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  // The last sample is the program's last period (its time within a period of the end) unless it was
  // stopped; a missed last period or two leaves a little more.
  if (recorded_to_s() < duration_s - 3.0 * period_s) {
    throw Refused("identification stopped before its end (at t = " + std::to_string(recorded_to_s()) +
                  " s of " + std::to_string(duration_s) + " s)");
  }
  return record;
}

// The record as a telemetry-like CSV: a row per sample, the excited HCS's command and position, the others'
// commands 0 (vented) and their positions not recorded (nan).
void write_record(const std::string& path, const Collected& record, std::size_t hcs_count) {
  std::ostringstream csv;
  csv.precision(9);
  csv << "# program.type = \"identify\"\n# source = \"rispactl identify\"\nt,state,phase";
  for (const char* column : {"cmd", "meas"})
    for (std::size_t i = 1; i <= hcs_count; ++i) csv << ',' << column << i;
  csv << '\n';
  for (std::size_t k = 0; k < record.phase.size(); ++k) {
    const std::size_t excited = record.phase[k];
    csv << record.t_s[k] << ",running," << excited;
    for (std::size_t i = 1; i <= hcs_count; ++i) csv << ',' << (i == excited ? record.command_kpa[k] : 0.0);
    for (std::size_t i = 1; i <= hcs_count; ++i) {
      csv << ',';
      if (i == excited) {
        csv << record.position_mm[k];
      } else {
        csv << "nan";
      }
    }
    csv << '\n';
  }
  config::write_file_atomically(path, csv.str());
}

control::IdentifiedHcs fit_one(const Collected& record, std::size_t index, double period_s,
                               const control::RadialModel& prior, std::ostream& out) {
  std::vector<double> t_s, command_kpa, position_mm;
  for (std::size_t k = 0; k < record.phase.size(); ++k) {
    if (static_cast<std::size_t>(record.phase[k]) != index) continue;
    t_s.push_back(record.t_s[k]);
    command_kpa.push_back(record.command_kpa[k]);
    position_mm.push_back(record.position_mm[k]);
  }
  if (t_s.empty()) throw Refused("no record of HCS " + std::to_string(index));
  std::size_t filled = 0;
  const control::IdentificationRecord one =
      control::uniform_record(t_s, command_kpa, position_mm, period_s, filled);
  const auto periods = one.command_kpa.size();
  if (filled > 0) {
    out << "HCS " << index << ": " << filled << " of " << periods
        << " periods missed by the loop, filled in (command held, position interpolated)\n";
  }
  if (static_cast<double>(filled) > kMaxFilledShare * static_cast<double>(periods)) {
    throw Refused("HCS " + std::to_string(index) + ": " + std::to_string(filled) + " of " +
                  std::to_string(periods) + " periods missed, more than " +
                  std::to_string(static_cast<int>(100 * kMaxFilledShare)) +
                  " %: the loop did not keep its period (rispactl stats; rispad --check-rt)");
  }
  const double from_s = t_s.front();
  const double to_s = from_s + static_cast<double>(periods - 1) * period_s;
  return {index, from_s, to_s, control::identify_hcs(one, prior)};
}

int run(const Requester& request, const IdentifyRigOptions& options, std::ostream& out) {
  const nlohmann::json info = checked(request({{"cmd", "identify"}, {"action", "info"}}));
  const auto hcs_count = info.at("hcs").get<std::size_t>();
  const std::size_t chosen = hcs_choice(options.hcs, hcs_count);
  const double period_s = info.at("period_s").get<double>();
  const nlohmann::json started =
      checked(request({{"cmd", "identify"}, {"action", "start"}, {"hcs", chosen}}));
  const double duration_s = started.at("duration_s").get<double>();
  out << "identify: " << (chosen == 0 ? "every HCS in turn" : "HCS " + std::to_string(chosen)) << ", "
      << duration_s << " s of rig time (model in use: " << info.value("model_source", "?") << ")\n"
      << std::flush;
  const Collected record = collect(request, duration_s, period_s, options.stalled_after, out);
  if (!options.record.empty()) write_record(options.record, record, hcs_count);

  std::vector<control::IdentifiedHcs> fits;
  for (std::size_t i = 1; i <= hcs_count; ++i) {
    if (chosen != 0 && chosen != i) continue;
    fits.push_back(fit_one(record, i, period_s, prior_of(info.at("model").at(i - 1)), out));
  }
  const std::string config = info.at("config").get<std::string>();
  const std::string source = "rispactl identify on rispad (" + config + ")";
  out << control::identification_text(fits);
  if (!options.json.empty()) {
    std::ofstream json(options.json);
    json << control::identification_json(fits, source).dump(2) << "\n";
    if (!json) throw Refused(options.json + ": cannot write it");
  }
  for (const control::IdentifiedHcs& h : fits) {
    if (!h.fit.ok()) {
      out << "identify: HCS " << h.index << ": " << h.fit.problem << "; no model written"
          << (options.record.empty() ? "" : " (the record is in " + options.record + ")") << "\n";
      return 1;
    }
  }
  const std::string text = control::identified_model_toml(fits, source, control::utc_now());
  if (!options.output.empty()) {
    config::write_file_atomically(options.output, text);
    out << "wrote " << options.output << " (not included: add it to the configuration's include = [...])\n";
    return 0;
  }
  const std::filesystem::path output = std::filesystem::path(config).parent_path() / "identified_model.toml";
  config::write_file_atomically(output.string(), text);
  const bool included = config::add_include(config, output.filename().string());
  out << "wrote " << output.string() << (included ? "; included it from " : "; already included from ")
      << config << "\nrun `rispactl reload-model` to use it\n";
  return 0;
}

}  // namespace

int identify_rig(const Requester& request, const IdentifyRigOptions& options, std::ostream& out) {
  try {
    return run(request, options, out);
  } catch (const std::exception& problem) {  // Refused, a configuration or a reply that does not parse
    out << "identify: " << problem.what() << "; nothing written\n";
  }
  return 1;
}

}  // namespace rispa::commissioning
