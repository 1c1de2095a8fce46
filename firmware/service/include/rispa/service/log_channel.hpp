#pragma once
// Logging from the control thread without formatting, locking or I/O on it: the thread posts a
// fixed-size LogEvent (a pointer to a static LogMessage plus up to four numbers) into a lock-free
// ring; a normal thread formats the events and hands each line to a sink (stderr/journal).
// Rate-limited messages print at most once per interval; the count of the suppressed ones is
// appended to the next line or printed on its own when the interval ends.
//
// Usage (daemon):
//   inline constexpr LogMessage kOverrun{Severity::warning, "control cycle overran", {"exec_us",
//   "period_us"}, true}; log.post(kOverrun, {exec_us, period_us});   // on the control thread
//   -> "warning: control cycle overran exec_us=23456 period_us=20000 (37 similar suppressed in 1.0 s)"

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <thread>
#include <unordered_map>

#include "rispa/service/spsc_ring.hpp"

namespace rispa::service {

// syslog priorities, so the journal sink can tag lines.
enum class Severity : uint8_t { error = 3, warning = 4, notice = 5, info = 6, debug = 7 };
const char* severity_name(Severity severity) noexcept;

inline constexpr std::size_t kLogValues = 4;

// Must have static storage duration: events keep a pointer to it. Unused fields are nullptr.
struct LogMessage {
  Severity severity = Severity::info;
  const char* text = "";
  std::array<const char*, kLogValues> fields{};
  bool rate_limited = false;
};

struct LogEvent {
  const LogMessage* message = nullptr;
  int64_t time_ns = 0;  // CLOCK_MONOTONIC when posted
  std::array<double, kLogValues> values{};
};

// "severity: text field=value ..." (values as %g), without a newline.
std::string format_event(const LogEvent& event);

// Receives one finished line (no newline). Called on the log thread only.
using LogSink = std::function<void(Severity severity, const std::string& line)>;
// Writes to stderr; adds the "<N>" syslog prefix when stderr is connected to the journal
// (JOURNAL_STREAM matches stderr), so journalctl shows the right priority.
LogSink stderr_sink();

class LogChannel {
 public:
  static constexpr std::size_t kCapacity = 256;
  static constexpr int64_t kDefaultRateLimitNs = 1'000'000'000;

  explicit LogChannel(LogSink sink, int64_t rate_limit_interval_ns = kDefaultRateLimitNs);
  ~LogChannel();  // stop()
  LogChannel(const LogChannel&) = delete;
  LogChannel& operator=(const LogChannel&) = delete;
  LogChannel(LogChannel&&) = delete;
  LogChannel& operator=(LogChannel&&) = delete;

  // Producer (one thread, normally the control thread). False (and counted) when the ring is full.
  bool post(const LogMessage& message, const std::array<double, kLogValues>& values = {}) noexcept;
  bool post_at(int64_t time_ns, const LogMessage& message,
               const std::array<double, kLogValues>& values = {}) noexcept;

  // Starts the formatting thread (polls the ring every poll_ms). Without it, call process().
  void start(int poll_ms = 10);
  // Formats what is queued, flushes pending suppression counts, joins the thread. Idempotent.
  void stop();
  // Consumer step: formats queued events; prints suppression summaries whose interval ended
  // before now_ns. Returns the number of lines written. Only from the consumer (the log thread,
  // or the test thread when start() was not called).
  std::size_t process(int64_t now_ns);

  [[nodiscard]] uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  struct RateState {
    int64_t window_start_ns = 0;  // when the last line for this message was printed
    uint64_t suppressed = 0;
  };
  void emit(const LogEvent& event, uint64_t suppressed, int64_t window_ns);
  std::size_t flush_suppressed(int64_t now_ns, bool force);

  SpscRing<LogEvent, kCapacity> ring_;
  std::atomic<uint64_t> dropped_{0};
  LogSink sink_;
  int64_t rate_limit_ns_;
  std::unordered_map<const LogMessage*, RateState> rate_;  // consumer thread only
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace rispa::service
