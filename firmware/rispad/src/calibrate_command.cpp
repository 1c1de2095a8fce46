#include "rispa/daemon/calibrate_command.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "drivers/vcnl4040/registers.hpp"

namespace rispa::daemon {
namespace {

using service::error_reply;

// Empty when a calibration may run: idle, no fault latched.
std::optional<std::string> not_ready(const PublishedStatus& status) {
  const State state = status.state.get();
  if (state != State::idle) {
    return "a calibration runs only while rispad is idle and healthy (it is " +
           std::string(to_string(state)) + ")";
  }
  if (status.faults.get() != 0)
    return std::string("a calibration needs a healthy rig: clear the faults first");
  return std::nullopt;
}

nlohmann::json info(const Configuration& configuration, const CalibrationSampling& sampling) {
  nlohmann::json strokes = nlohmann::json::array();
  for (const auto& hcs : configuration.model.hcs) strokes.push_back(hcs.stroke_m * 1e3);
  nlohmann::json full_scale = nlohmann::json::array();
  for (const auto& sensor : configuration.daemon.sensors)
    full_scale.push_back(drivers::vcnl4040::full_scale_counts(sensor.output_16bit));
  std::error_code error;
  const auto path = std::filesystem::absolute(configuration.path, error);
  return {
      {"ok", true},
      {"hcs", configuration.hcs_count()},
      {"backend", to_string(configuration.daemon.backend)},
      {"config", error ? configuration.path : path.lexically_normal().string()},
      {"stroke_mm", strokes},
      {"table_mm", {configuration.daemon.limits.stroke_min_mm, configuration.daemon.limits.stroke_max_mm}},
      {"full_scale_counts", full_scale},
      {"simulated_gauge", sampling.holds != nullptr},
      {"period_s", static_cast<double>(configuration.daemon.loop.period_ns) * 1e-9}};
}

// Each HCS's hold position (mm), from one value or one per HCS; NaN for none.
std::vector<double> hold_positions(const nlohmann::json& field, const Configuration& configuration) {
  const std::size_t n = configuration.hcs_count();
  std::vector<double> held;
  for (const auto& value : field.is_array() ? field : nlohmann::json::array({field})) {
    if (!value.is_number()) throw std::invalid_argument("calibrate: hold_mm holds numbers (mm)");
    held.push_back(value.get<double>());
  }
  if (held.size() == 1) held.assign(n, held.front());
  if (held.size() != n)
    throw std::invalid_argument("calibrate: hold_mm needs 1 or " + std::to_string(n) + " values");
  for (std::size_t i = 0; i < n; ++i) {
    const double stroke_mm = configuration.model.hcs[i].stroke_m * 1e3;
    if (!(held[i] >= 0.0 && held[i] <= stroke_mm)) {
      throw std::invalid_argument("calibrate: hold_mm of HCS " + std::to_string(i + 1) + " lies in [0, " +
                                  std::to_string(stroke_mm) + "] mm");
    }
  }
  return held;
}

struct SampleRequest {
  std::size_t samples = 50;
  std::size_t settle_periods = 15;
  std::vector<double> hold_mm;  // empty: no hold
};

SampleRequest parse_sample(const nlohmann::json& request, const Configuration& configuration,
                           const CalibrationSampling& sampling) {
  SampleRequest parsed;
  const double period_s = static_cast<double>(configuration.daemon.loop.period_ns) * 1e-9;
  for (const auto& [key, value] : request.items()) {
    if (key == "cmd" || key == "action") continue;
    if (key == "samples") {
      if (!value.is_number_integer() || value.get<int64_t>() < 10 ||
          value.get<int64_t>() > static_cast<int64_t>(CountSampler::kMaxSamples))
        throw std::invalid_argument("calibrate: samples is an integer in [10, 1000]");
      parsed.samples = value.get<std::size_t>();
    } else if (key == "settle_s") {
      if (!value.is_number() || !(value.get<double>() >= 0.0 && value.get<double>() <= 10.0))
        throw std::invalid_argument("calibrate: settle_s lies in [0, 10] s");
      parsed.settle_periods = static_cast<std::size_t>(std::ceil(value.get<double>() / period_s));
    } else if (key == "hold_mm") {
      if (sampling.holds == nullptr) {
        throw std::invalid_argument(
            "calibrate: hold_mm exists only on the simulated rig; on the board place the gauge blocks");
      }
      parsed.hold_mm = hold_positions(value, configuration);
    } else {
      throw std::invalid_argument("calibrate: unknown key (keys: action, samples, settle_s, hold_mm)");
    }
  }
  return parsed;
}

class Collection {
 public:
  Collection(const CalibrationSampling& sampling, const Configuration& configuration,
             const PublishedStatus& status)
      : sampling_(sampling),
        status_(status),
        hcs_count_(configuration.hcs_count()),
        period_(std::chrono::nanoseconds(configuration.daemon.loop.period_ns)) {}
  ~Collection() { release(); }
  Collection(const Collection&) = delete;
  Collection& operator=(const Collection&) = delete;
  Collection(Collection&&) = delete;
  Collection& operator=(Collection&&) = delete;

  void hold(const std::vector<double>& positions_mm) {
    uint64_t sequence = 0;
    for (std::size_t i = 0; i < hcs_count_; ++i) sequence = sampling_.holds->post(i, positions_mm[i]);
    held_ = true;
    wait_for([&] { return sampling_.holds->applied(sequence); }, 200, "take the hold");
  }

  // Waits for `samples` periods of counts (the previous collection done first).
  void collect(std::size_t samples) {
    CountSampler& sampler = *sampling_.sampler;
    wait_for([&] { return sampler.idle(); }, CountSampler::kMaxSamples + 100, "finish a collection");
    sampler.open(samples);
    wait_for([&] { return sampler.collected() >= samples; }, 3 * samples + 100, "collect the counts");
  }

 private:
  template <typename Done>
  void wait_for(Done done, std::size_t periods, const char* what) {
    // Generous in wall time (the loop may run in virtual time, or late): the bound only ends a hang.
    const auto deadline = std::chrono::steady_clock::now() + period_ * periods + std::chrono::seconds(5);
    while (!done()) {
      if (auto problem = not_ready(status_)) throw std::runtime_error(*problem + " (during the collection)");
      if (status_.finished.get() || std::chrono::steady_clock::now() > deadline)
        throw std::runtime_error(std::string("calibrate: the control loop did not ") + what);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  void release() noexcept {
    if (!held_) return;
    for (std::size_t i = 0; i < hcs_count_; ++i)
      (void)sampling_.holds->post(i, std::numeric_limits<double>::quiet_NaN());
    held_ = false;
  }

  const CalibrationSampling& sampling_;
  const PublishedStatus& status_;
  std::size_t hcs_count_;
  std::chrono::nanoseconds period_;
  bool held_ = false;
};

nlohmann::json sample(const SampleRequest& request, const CalibrationSampling& sampling,
                      const Configuration& configuration, const PublishedStatus& status) {
  Collection collection(sampling, configuration, status);
  if (!request.hold_mm.empty()) collection.hold(request.hold_mm);
  if (request.settle_periods > 0)
    collection.collect(std::min(request.settle_periods, CountSampler::kMaxSamples));
  collection.collect(request.samples);
  if (auto problem = not_ready(status)) throw std::runtime_error(*problem + " (during the collection)");
  nlohmann::json counts = nlohmann::json::array();
  for (std::size_t i = 0; i < configuration.hcs_count(); ++i) {
    nlohmann::json series = nlohmann::json::array();
    for (std::size_t k = 0; k < request.samples; ++k) series.push_back(sampling.sampler->counts(k, i));
    counts.push_back(std::move(series));
  }
  nlohmann::json reply = {{"ok", true}, {"samples", request.samples}, {"counts", counts}};
  if (!request.hold_mm.empty()) reply["hold_mm"] = request.hold_mm;
  return reply;
}

}  // namespace

service::CommandResult calibrate_command(const nlohmann::json& request, const CalibrationSampling& sampling,
                                         const Configuration& configuration, const PublishedStatus& status) {
  if (sampling.sampler == nullptr) return error_reply("calibrate: this rispad collects no counts");
  const auto action = request.find("action");
  if (action == request.end() || !action->is_string())
    return error_reply("calibrate needs an action: info or sample");
  if (*action == "info") return info(configuration, sampling);
  if (*action != "sample") return error_reply("calibrate: unknown action (info, sample)");
  SampleRequest parsed;
  try {
    parsed = parse_sample(request, configuration, sampling);
  } catch (const std::invalid_argument& problem) {
    return error_reply(problem.what());
  }
  if (auto problem = not_ready(status)) {
    nlohmann::json reply = error_reply(*problem);
    reply["state"] = to_string(status.state.get());
    return reply;
  }
  return service::CommandResult::later([parsed, sampling, &configuration, &status]() -> nlohmann::json {
    try {
      return sample(parsed, sampling, configuration, status);
    } catch (const std::runtime_error& problem) {
      nlohmann::json reply = error_reply(problem.what());
      reply["state"] = to_string(status.state.get());
      return reply;
    }
  });
}

}  // namespace rispa::daemon
