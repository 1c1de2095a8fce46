#pragma once
// rispa-web's server-side history: the samples of the last `window_s` (decimated to `rate_hz`), so a
// reload or a second browser draws the same traces as the first. Thread-safe; waiters are woken on
// every new sample and every change of the link to rispad.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace rispa::web {

struct Sample {
  uint64_t seq = 0;  // rispad's period number
  double t_s = 0.0;
  std::string state;
  std::vector<double> position_mm;
  std::vector<double> reference_mm;
  std::vector<double> command_kpa;
  std::vector<double> pressure_kpa;
  double latency_us = 0.0;
  double exec_us = 0.0;
};

// A sample line of rispad's subscription (throws nlohmann::json::exception when it lacks a field).
Sample sample_from_json(const nlohmann::json& line);
nlohmann::json to_json(const Sample& sample);

class History {
 public:
  History(double window_s, double rate_hz) : capacity_(static_cast<std::size_t>(window_s * rate_hz) + 1) {}

  // From the feed thread.
  void add(Sample sample);
  void set_status(nlohmann::json status);
  // Connected: a new subscription (its hcs count); disconnected: status cleared, never shown stale.
  void set_connected(bool connected, std::size_t hcs = 0);

  // The implicit move constructor moves a nlohmann::json, whose move is noexcept; clang-tidy 14 follows
  // it into the json's code that can throw all the same.
  struct View {            // NOLINT(bugprone-exception-escape)
    uint64_t version = 0;  // changes with every add / status / link change
    bool connected = false;
    std::size_t hcs = 0;
    nlohmann::json status;                // null while disconnected
    std::vector<nlohmann::json> samples;  // those after `after_seq` (all with after_seq 0)
    uint64_t last_seq = 0;
  };
  // What changed since `version` (waits up to `timeout` for a change when nothing has).
  View wait(uint64_t version, uint64_t after_seq, std::chrono::milliseconds timeout);
  // The whole window as CSV: t_s,state,pos1..N,ref1..N,cmd1..N,p1..N.
  std::string csv();
  [[nodiscard]] std::size_t capacity() const noexcept { return capacity_; }

 private:
  View view_locked(uint64_t after_seq) const;

  const std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Sample> samples_;
  nlohmann::json status_;
  bool connected_ = false;
  std::size_t hcs_ = 0;
  uint64_t version_ = 1;
};

}  // namespace rispa::web
