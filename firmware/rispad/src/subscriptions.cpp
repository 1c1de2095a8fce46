#include "rispa/daemon/subscriptions.hpp"

#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <stdexcept>
#include <system_error>

#include "rispa/config/bounded_text.hpp"

namespace rispa::daemon {

struct SubscriptionServer::Subscriber {
  int fd = -1;
  Subscription subscription;
  uint64_t next_sequence = 0;  // the next record it is due
  uint64_t skipped = 0;        // samples it was due but did not get (its lines piled up, or lapped)
  std::chrono::steady_clock::time_point next_status;
  std::chrono::steady_clock::time_point last_taken;  // when it last took bytes (or subscribed)
  std::string out;
};

namespace {

std::string line_of(const nlohmann::json& value) {
  return value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + '\n';
}

nlohmann::json per_hcs(const std::array<double, kMaxHcs>& values, std::size_t count) {
  return std::vector<double>(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(count));
}

void add_field(nlohmann::json& sample, const std::string& field, const TelemetryRecord& record,
               std::size_t hcs) {
  if (field == "state") {
    sample[field] = to_string(record.state);
  } else if (field == "valve_enable") {
    sample[field] = record.valve_enable;
  } else if (field == "faults") {
    sample[field] = record.faults;
  } else if (field == "program_t_s") {
    sample[field] = record.program_t_s;
  } else if (field == "phase") {
    sample[field] = record.phase;
  } else if (field == "reference_mm") {
    sample[field] = per_hcs(record.reference_mm, hcs);
  } else if (field == "reference_requested_mm") {
    sample[field] = per_hcs(record.requested_mm, hcs);
  } else if (field == "position_mm") {
    sample[field] = per_hcs(record.measured_mm, hcs);
  } else if (field == "estimate_mm") {
    sample[field] = per_hcs(record.estimate_mm, hcs);
  } else if (field == "command_kpa") {
    sample[field] = per_hcs(record.command_kpa, hcs);
  } else if (field == "pressure_kpa") {
    sample[field] = per_hcs(record.pressure_kpa, hcs);
  } else if (field == "saturated_s") {
    sample[field] = per_hcs(record.saturated_s, hcs);
  } else if (field == "latency_us") {
    sample[field] = static_cast<double>(record.latency_ns) * 1e-3;
  } else if (field == "exec_us") {
    sample[field] = static_cast<double>(record.exec_ns) * 1e-3;
  } else if (field == "missed_periods") {
    sample[field] = record.missed_periods;
  }
}

}  // namespace

const std::vector<std::string>& subscription_fields() {
  static const std::vector<std::string> fields{"state",
                                               "valve_enable",
                                               "faults",
                                               "program_t_s",
                                               "phase",
                                               "reference_mm",
                                               "reference_requested_mm",
                                               "position_mm",
                                               "estimate_mm",
                                               "command_kpa",
                                               "pressure_kpa",
                                               "saturated_s",
                                               "latency_us",
                                               "exec_us",
                                               "missed_periods"};
  return fields;
}

Subscription parse_subscription(const nlohmann::json& request, double loop_hz) {
  Subscription subscription;
  for (const auto& [key, value] : request.items()) {
    if (key != "cmd" && key != "rate_hz" && key != "fields" && key != "status_hz")
      throw std::invalid_argument("unknown key '" + config::bounded(key) + "'");
  }
  std::array<char, 32> loop_text{};
  std::snprintf(loop_text.data(), loop_text.size(), "%g", loop_hz);
  if (const auto rate = request.find("rate_hz"); rate != request.end()) {
    if (!rate->is_number() || !(rate->get<double>() > 0.0 && rate->get<double>() <= loop_hz)) {
      throw std::invalid_argument(std::string("rate_hz lies in (0, ") + loop_text.data() +
                                  "] (the loop's rate)");
    }
    subscription.every = static_cast<uint64_t>(std::max(1.0, std::round(loop_hz / rate->get<double>())));
  }
  if (const auto status = request.find("status_hz"); status != request.end()) {
    if (!status->is_number() || !(status->get<double>() >= 0.0 && status->get<double>() <= 10.0))
      throw std::invalid_argument("status_hz lies in [0, 10] (0: no status lines)");
    subscription.status_hz = status->get<double>();
  }
  const auto& known = subscription_fields();
  const auto fields = request.find("fields");
  if (fields == request.end()) {
    subscription.fields = known;
    return subscription;
  }
  if (!fields->is_array()) throw std::invalid_argument("fields is a list of names");
  std::vector<bool> wanted(known.size(), false);
  for (const auto& field : *fields) {
    const auto name = field.is_string() ? field.get<std::string>() : std::string();
    const auto at = std::find(known.begin(), known.end(), name);
    if (at == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw std::invalid_argument("unknown field '" + config::bounded(name) + "' (known: " + list + ")");
    }
    wanted[static_cast<std::size_t>(at - known.begin())] = true;
  }
  for (std::size_t i = 0; i < known.size(); ++i) {
    if (wanted[i]) subscription.fields.push_back(known[i]);
  }
  return subscription;
}

SubscriptionServer::SubscriptionServer(const RecordBroadcast& records, std::function<nlohmann::json()> status,
                                       SubscriptionOptions options)
    : records_(records),
      status_(std::move(status)),
      options_(options),
      wake_fd_(::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK)),
      cursor_(records.published()) {
  if (wake_fd_ < 0) throw std::system_error(errno, std::generic_category(), "eventfd");
  thread_ = std::thread([this] { run(); });
}

SubscriptionServer::~SubscriptionServer() { stop(); }

void SubscriptionServer::stop() {
  if (!thread_.joinable()) return;
  {
    const std::lock_guard lock(new_mutex_);
    stopping_ = true;
  }
  const uint64_t one = 1;
  [[maybe_unused]] const ssize_t woken = ::write(wake_fd_, &one, sizeof(one));
  thread_.join();
  for (auto& subscriber : subscribers_) ::close(subscriber.fd);
  subscribers_.clear();
  for (auto& [fd, subscription] : incoming_) ::close(fd);
  incoming_.clear();
  ::close(wake_fd_);
  count_.store(0, std::memory_order_relaxed);
}

void SubscriptionServer::add(int fd, const Subscription& subscription) {
  {
    const std::lock_guard lock(new_mutex_);
    if (!stopping_) {
      incoming_.emplace_back(fd, subscription);
      const uint64_t one = 1;
      [[maybe_unused]] const ssize_t woken = ::write(wake_fd_, &one, sizeof(one));
      return;
    }
  }
  ::close(fd);  // shutting down
}

void SubscriptionServer::take_new() {
  std::vector<std::pair<int, Subscription>> incoming;
  {
    const std::lock_guard lock(new_mutex_);
    incoming.swap(incoming_);
  }
  const auto now = std::chrono::steady_clock::now();
  for (auto& [fd, subscription] : incoming) {
    if (subscribers_.size() >= options_.max_subscribers) {
      const std::string line = line_of(service::error_reply(
          "too many subscribers (" + std::to_string(options_.max_subscribers) + " are streaming)"));
      [[maybe_unused]] const ssize_t sent = ::send(fd, line.data(), line.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
      ::close(fd);
      continue;
    }
    Subscriber subscriber;
    subscriber.fd = fd;
    subscriber.subscription = std::move(subscription);
    subscriber.next_sequence = cursor_;
    subscriber.next_status = now;
    subscriber.last_taken = now;
    const auto every = static_cast<double>(subscriber.subscription.every);
    subscriber.out = line_of({{"ok", true},
                              {"type", "subscribed"},
                              {"rate_hz", options_.loop_hz / every},
                              {"every", subscriber.subscription.every},
                              {"status_hz", subscriber.subscription.status_hz},
                              {"fields", subscriber.subscription.fields},
                              {"hcs", options_.hcs_count},
                              {"loop_hz", options_.loop_hz}});
    subscribers_.push_back(std::move(subscriber));
  }
}

void SubscriptionServer::offer(const TelemetryRecord& record, uint64_t sequence) {
  for (auto& subscriber : subscribers_) {
    if (sequence < subscriber.next_sequence) continue;
    // Due now; those it was due meanwhile but never got (lapped) are skipped.
    subscriber.skipped += (sequence - subscriber.next_sequence) / subscriber.subscription.every;
    subscriber.next_sequence = sequence + subscriber.subscription.every;
    if (subscriber.out.size() > options_.max_buffered_bytes) {
      ++subscriber.skipped;  // it is not taking its lines: decimated, the loop never waits
      continue;
    }
    nlohmann::json sample = {{"type", "sample"}, {"seq", sequence}, {"t_s", record.t_s}};
    for (const auto& field : subscriber.subscription.fields)
      add_field(sample, field, record, options_.hcs_count);
    sample["skipped"] = subscriber.skipped;
    subscriber.out += line_of(sample);
  }
}

void SubscriptionServer::send_status(std::chrono::steady_clock::time_point now) {
  nlohmann::json status;  // built once for every subscriber due
  for (auto& subscriber : subscribers_) {
    if (subscriber.subscription.status_hz <= 0.0 || now < subscriber.next_status) continue;
    if (subscriber.out.size() > options_.max_buffered_bytes) continue;
    if (status.is_null()) {
      status = status_ ? status_() : nlohmann::json::object();
      status["type"] = "status";
    }
    subscriber.next_status =
        now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                  std::chrono::duration<double>(1.0 / subscriber.subscription.status_hz));
    subscriber.out += line_of(status);
  }
}

bool SubscriptionServer::flush(Subscriber& subscriber, std::chrono::steady_clock::time_point now) const {
  while (!subscriber.out.empty()) {
    const ssize_t n =
        ::send(subscriber.fd, subscriber.out.data(), subscriber.out.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) return false;  // it hung up
      break;
    }
    subscriber.out.erase(0, static_cast<std::size_t>(n));
    subscriber.last_taken = now;
  }
  if (subscriber.out.empty()) subscriber.last_taken = now;
  return now - subscriber.last_taken < options_.stall_timeout;
}

void SubscriptionServer::run() {
  std::vector<pollfd> fds;
  for (;;) {
    fds.clear();
    fds.push_back({wake_fd_, POLLIN, 0});
    // Input is read (and ignored) only to see a hang-up; POLLOUT when lines are waiting.
    for (const auto& subscriber : subscribers_) {
      fds.push_back({subscriber.fd, static_cast<short>(POLLIN | (subscriber.out.empty() ? 0 : POLLOUT)), 0});
    }
    const int timeout_ms = static_cast<int>(options_.poll_interval.count());
    if (::poll(fds.data(), fds.size(), timeout_ms) < 0 && errno != EINTR) return;
    const bool woken = fds[0].revents != 0;
    if (woken) {
      uint64_t count = 0;
      [[maybe_unused]] const ssize_t drained = ::read(wake_fd_, &count, sizeof(count));
      const std::lock_guard lock(new_mutex_);
      if (stopping_) return;
    }
    std::vector<bool> gone(subscribers_.size(), false);
    for (std::size_t i = 0; i < subscribers_.size(); ++i) {
      if ((fds[i + 1].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
      std::array<char, 512> discard{};
      const ssize_t n = ::recv(subscribers_[i].fd, discard.data(), discard.size(), MSG_DONTWAIT);
      gone[i] = n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR);
    }
    // Every record published since the last round, as far as the ring still holds them.
    const uint64_t published = records_.published();
    // (Those overwritten before it got to them count as skipped for whoever was due them.)
    if (published - cursor_ > RecordBroadcast::capacity()) cursor_ = published - RecordBroadcast::capacity();
    for (; cursor_ < published; ++cursor_) {
      if (const auto record = records_.read(cursor_)) offer(*record, cursor_);
    }
    const auto now = std::chrono::steady_clock::now();
    send_status(now);
    std::vector<Subscriber> kept;
    kept.reserve(subscribers_.size());
    for (std::size_t i = 0; i < subscribers_.size(); ++i) {
      if (!gone[i] && flush(subscribers_[i], now)) {
        kept.push_back(std::move(subscribers_[i]));
      } else {
        ::close(subscribers_[i].fd);
        dropped_.fetch_add(1, std::memory_order_relaxed);
      }
    }
    subscribers_ = std::move(kept);
    if (woken) take_new();  // after the round: fds matched the subscribers polled
    count_.store(subscribers_.size(), std::memory_order_relaxed);
  }
}

service::CommandResult SubscribingCommands::handle(const std::string& cmd, const nlohmann::json& request) {
  if (cmd != "subscribe") return commands_.handle(cmd, request);
  Subscription subscription;
  try {
    subscription = parse_subscription(request, loop_hz_);
  } catch (const std::invalid_argument& problem) {
    return service::error_reply(problem.what());
  }
  return service::CommandResult::handing_over(
      [this, subscription](int fd) { subscriptions_.add(fd, subscription); });
}

}  // namespace rispa::daemon
