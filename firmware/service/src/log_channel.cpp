#include "rispa/service/log_channel.hpp"

#include <sys/stat.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "rispa/service/periodic_clock.hpp"

namespace rispa::service {
namespace {

// True when stderr is the journal stream systemd set up (JOURNAL_STREAM="<device>:<inode>").
bool stderr_is_journal() {
  const char* stream = std::getenv("JOURNAL_STREAM");
  if (stream == nullptr) return false;
  struct stat st {};
  if (::fstat(2, &st) != 0) return false;
  unsigned long long device = 0;
  unsigned long long inode = 0;
  if (std::sscanf(stream, "%llu:%llu", &device, &inode) != 2) return false;
  return device == st.st_dev && inode == st.st_ino;
}

}  // namespace

const char* severity_name(Severity severity) noexcept {
  switch (severity) {
    case Severity::error:
      return "error";
    case Severity::warning:
      return "warning";
    case Severity::notice:
      return "notice";
    case Severity::info:
      return "info";
    case Severity::debug:
      return "debug";
  }
  return "unknown";
}

std::string format_event(const LogEvent& event) {
  std::string line = severity_name(event.message->severity);
  line += ": ";
  line += event.message->text;
  std::array<char, 32> number{};
  for (std::size_t i = 0; i < kLogValues; ++i) {
    if (event.message->fields[i] == nullptr) continue;
    std::snprintf(number.data(), number.size(), "%g", event.values[i]);
    line += ' ';
    line += event.message->fields[i];
    line += '=';
    line += number.data();
  }
  return line;
}

LogSink stderr_sink() {
  const bool journal = stderr_is_journal();
  return [journal](Severity severity, const std::string& line) {
    if (journal) {
      std::fprintf(stderr, "<%d>%s\n", static_cast<int>(severity), line.c_str());
    } else {
      std::fprintf(stderr, "rispad: %s\n", line.c_str());
    }
  };
}

LogChannel::LogChannel(LogSink sink, int64_t rate_limit_interval_ns)
    : sink_(std::move(sink)), rate_limit_ns_(rate_limit_interval_ns) {}

LogChannel::~LogChannel() { stop(); }

bool LogChannel::post(const LogMessage& message, const std::array<double, kLogValues>& values) noexcept {
  return post_at(monotonic_now_ns(), message, values);
}

bool LogChannel::post_at(int64_t time_ns, const LogMessage& message,
                         const std::array<double, kLogValues>& values) noexcept {
  if (ring_.try_push(LogEvent{&message, time_ns, values})) return true;
  dropped_.fetch_add(1, std::memory_order_relaxed);
  return false;
}

void LogChannel::start(int poll_ms) {
  if (thread_.joinable()) return;
  running_.store(true, std::memory_order_release);
  thread_ = std::thread([this, poll_ms] {
    for (;;) {
      const bool last_round = !running_.load(std::memory_order_acquire);
      process(monotonic_now_ns());
      if (last_round) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(poll_ms));
    }
  });
}

void LogChannel::stop() {
  if (thread_.joinable()) {
    running_.store(false, std::memory_order_release);
    thread_.join();
  }
  process(monotonic_now_ns());
  flush_suppressed(0, true);
}

void LogChannel::emit(const LogEvent& event, uint64_t suppressed, int64_t window_ns) {
  std::string line = format_event(event);
  if (suppressed > 0) {
    std::array<char, 96> note{};
    std::snprintf(note.data(), note.size(), " (%llu similar suppressed in %.1f s)",
                  static_cast<unsigned long long>(suppressed), static_cast<double>(window_ns) * 1e-9);
    line += note.data();
  }
  sink_(event.message->severity, line);
}

std::size_t LogChannel::process(int64_t now_ns) {
  std::size_t lines = 0;
  while (const auto event = ring_.try_pop()) {
    if (!event->message->rate_limited) {
      emit(*event, 0, 0);
      ++lines;
      continue;
    }
    auto [it, first] = rate_.try_emplace(event->message, RateState{event->time_ns, 0});
    RateState& state = it->second;
    if (first) {
      emit(*event, 0, 0);
      ++lines;
    } else if (event->time_ns - state.window_start_ns >= rate_limit_ns_) {
      emit(*event, state.suppressed, event->time_ns - state.window_start_ns);
      ++lines;
      state = RateState{event->time_ns, 0};
    } else {
      ++state.suppressed;
    }
  }
  return lines + flush_suppressed(now_ns, false);
}

// A burst that stopped leaves a count nobody would print: report it once its window is over.
std::size_t LogChannel::flush_suppressed(int64_t now_ns, bool force) {
  std::size_t lines = 0;
  std::array<char, 160> line{};
  for (auto& [message, state] : rate_) {
    if (state.suppressed == 0 || (!force && now_ns - state.window_start_ns < rate_limit_ns_)) continue;
    std::snprintf(line.data(), line.size(), "%s: %s: %llu more suppressed", severity_name(message->severity),
                  message->text, static_cast<unsigned long long>(state.suppressed));
    sink_(message->severity, line.data());
    ++lines;
    state = RateState{now_ns, 0};
  }
  return lines;
}

}  // namespace rispa::service
