#pragma once
// `subscribe` on the command socket: the connection leaves the command server and streams JSON lines
// from the subscription thread (never the control thread), which reads the per-period records the loop
// publishes into a RecordBroadcast (wait-free for the loop, whatever the subscribers do):
//   {"type":"subscribed","rate_hz":..,"every":..,"fields":[..],"hcs":N,"loop_hz":..}   once
//   {"type":"sample","seq":n,"t_s":..,<fields>..,"skipped":k}                          every `every`-th
//   period
//   {"type":"status",<the status command's reply>,"stats":{..}}                         at status_hz
// A subscriber that does not take its lines is decimated: while more than max_buffered_bytes wait for it,
// samples are skipped (counted in "skipped"); one that takes nothing for stall_timeout, or hangs up, is
// dropped. Lines the loop published faster than this thread read them (lapped) count as skipped too.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "rispa/daemon/record_broadcast.hpp"
#include "rispa/service/command_server.hpp"

namespace rispa::daemon {

// The fields a sample may carry (status names; per-HCS ones are arrays).
const std::vector<std::string>& subscription_fields();

struct Subscription {
  uint64_t every = 1;  // a sample every N-th period
  double status_hz = 2.0;
  std::vector<std::string> fields;  // validated, in subscription_fields() order
};

// From the request {"cmd":"subscribe","rate_hz":..,"fields":[..],"status_hz":..}; throws
// std::invalid_argument naming the key. rate_hz defaults to every period, fields to all of them.
Subscription parse_subscription(const nlohmann::json& request, double loop_hz);

struct SubscriptionOptions {
  double loop_hz = 50.0;
  std::size_t hcs_count = 0;
  std::size_t max_subscribers = 16;
  std::size_t max_buffered_bytes = std::size_t{64} * 1024;
  std::chrono::milliseconds stall_timeout{5000};
  std::chrono::milliseconds poll_interval{5};  // how often new records are looked for
};

class SubscriptionServer {
 public:
  // `status` builds the status lines (called on the subscription thread).
  SubscriptionServer(const RecordBroadcast& records, std::function<nlohmann::json()> status,
                     SubscriptionOptions options);
  ~SubscriptionServer();  // stop()
  SubscriptionServer(const SubscriptionServer&) = delete;
  SubscriptionServer& operator=(const SubscriptionServer&) = delete;
  SubscriptionServer(SubscriptionServer&&) = delete;
  SubscriptionServer& operator=(SubscriptionServer&&) = delete;

  // Takes the socket (any thread): it gets the "subscribed" line, or an error line and is closed
  // when max_subscribers are streaming already.
  void add(int fd, const Subscription& subscription);
  // Closes every subscriber and joins the thread. Idempotent.
  void stop();

  [[nodiscard]] std::size_t subscribers() const noexcept { return count_.load(std::memory_order_relaxed); }
  // Subscribers closed so far (hung up, stalled, or at stop()).
  [[nodiscard]] uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  struct Subscriber;
  void run();
  void take_new();
  void offer(const TelemetryRecord& record, uint64_t sequence);
  void send_status(std::chrono::steady_clock::time_point now);
  bool flush(Subscriber& subscriber, std::chrono::steady_clock::time_point now) const;  // false: drop it

  const RecordBroadcast& records_;
  std::function<nlohmann::json()> status_;
  SubscriptionOptions options_;
  int wake_fd_ = -1;
  std::vector<Subscriber> subscribers_;  // the thread's
  uint64_t cursor_ = 0;                  // the next record to read
  std::mutex new_mutex_;                 // guards incoming_ and stopping_
  std::vector<std::pair<int, Subscription>> incoming_;
  bool stopping_ = false;
  std::atomic<std::size_t> count_{0};
  std::atomic<uint64_t> dropped_{0};
  std::thread thread_;
};

// The daemon's commands plus `subscribe` (which hands the connection to `subscriptions`).
class SubscribingCommands final : public service::CommandHandler {
 public:
  SubscribingCommands(service::CommandHandler& commands, SubscriptionServer& subscriptions, double loop_hz)
      : commands_(commands), subscriptions_(subscriptions), loop_hz_(loop_hz) {}
  service::CommandResult handle(const std::string& cmd, const nlohmann::json& request) override;

 private:
  service::CommandHandler& commands_;
  SubscriptionServer& subscriptions_;
  double loop_hz_;
};

}  // namespace rispa::daemon
