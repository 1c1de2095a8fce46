#include "history.hpp"

#include <array>
#include <cstdio>

namespace rispa::web {

Sample sample_from_json(const nlohmann::json& line) {
  Sample sample;
  sample.seq = line.at("seq").get<uint64_t>();
  sample.t_s = line.at("t_s").get<double>();
  sample.state = line.at("state").get<std::string>();
  sample.position_mm = line.at("position_mm").get<std::vector<double>>();
  sample.reference_mm = line.at("reference_mm").get<std::vector<double>>();
  sample.command_kpa = line.at("command_kpa").get<std::vector<double>>();
  sample.pressure_kpa = line.at("pressure_kpa").get<std::vector<double>>();
  sample.latency_us = line.value("latency_us", 0.0);
  sample.exec_us = line.value("exec_us", 0.0);
  return sample;
}

nlohmann::json to_json(const Sample& sample) {
  return {{"seq", sample.seq},         {"t", sample.t_s},          {"state", sample.state},
          {"p", sample.position_mm},   {"r", sample.reference_mm}, {"c", sample.command_kpa},
          {"pk", sample.pressure_kpa}, {"lat", sample.latency_us}, {"exec", sample.exec_us}};
}

void History::add(Sample sample) {
  {
    const std::lock_guard lock(mutex_);
    // rispad restarted (its periods count from 0 again): the old run's traces would be misleading.
    if (!samples_.empty() && sample.seq <= samples_.back().seq) samples_.clear();
    samples_.push_back(std::move(sample));
    while (samples_.size() > capacity_) samples_.pop_front();
    ++version_;
  }
  changed_.notify_all();
}

void History::set_status(nlohmann::json status) {
  {
    const std::lock_guard lock(mutex_);
    status_ = std::move(status);
    ++version_;
  }
  changed_.notify_all();
}

void History::set_connected(bool connected, std::size_t hcs) {
  {
    const std::lock_guard lock(mutex_);
    connected_ = connected;
    if (connected) hcs_ = hcs;
    if (!connected) status_ = nullptr;
    ++version_;
  }
  changed_.notify_all();
}

History::View History::view_locked(uint64_t after_seq) const {
  View view;
  view.version = version_;
  view.connected = connected_;
  view.hcs = hcs_;
  view.status = status_;
  // A restarted rispad numbers from 0 again: a client past the newest sample gets the window anew.
  const bool restarted = !samples_.empty() && after_seq > samples_.back().seq;
  for (const Sample& sample : samples_) {
    if (sample.seq > after_seq || after_seq == 0 || restarted) view.samples.push_back(to_json(sample));
  }
  view.last_seq = samples_.empty() ? after_seq : samples_.back().seq;
  return view;
}

History::View History::wait(uint64_t version, uint64_t after_seq, std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, timeout, [&] { return version_ != version; });
  return view_locked(after_seq);
}

std::string History::csv() {
  const std::lock_guard lock(mutex_);
  std::string out = "t_s,state";
  for (const char* name : {"pos_mm", "ref_mm", "cmd_kpa", "p_kpa"}) {
    for (std::size_t i = 1; i <= hcs_; ++i) out += "," + std::string(name) + std::to_string(i);
  }
  out += '\n';
  std::array<char, 32> number{};
  for (const Sample& sample : samples_) {
    std::snprintf(number.data(), number.size(), "%.3f", sample.t_s);
    out += number.data();
    out += "," + sample.state;
    for (const auto* values :
         {&sample.position_mm, &sample.reference_mm, &sample.command_kpa, &sample.pressure_kpa}) {
      for (std::size_t i = 0; i < hcs_; ++i) {
        std::snprintf(number.data(), number.size(), ",%.5g", i < values->size() ? (*values)[i] : 0.0);
        out += number.data();
      }
    }
    out += '\n';
  }
  return out;
}

}  // namespace rispa::web
