#pragma once
// Telemetry leaves the control thread through push() (lock-free, never blocks, drops counted when
// the ring is full) and is written as CSV by a writer thread: the header (comment lines, then the column
// names), then one line per `every`-th record produced by a formatter the daemon supplies; `observe` sees
// every record (the summary). stop() (or the destructor) writes what is still queued and closes the file.
// Every record pushed ends up in exactly one of written(), lost() (the write failed or the formatter
// threw), decimated() (not one of the every-th) or still queued(); dropped() counts those never queued.
//
// The ring is stored inline (Capacity records): create the writer with std::make_unique before
// the loop is armed (and before mlockall), never on the control thread's stack.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <utility>

#include "rispa/service/spsc_ring.hpp"
#include "rispa/service/telemetry_output.hpp"

namespace rispa::service {

template <typename T>
struct CsvFormat {
  std::string header;                                            // column names, without '\n'
  std::function<void(const T& record, std::string& line)> line;  // appends one line, without '\n'
  std::function<void(const T& record)> observe{};                // every record, written or not (optional)
  uint64_t every = 1;         // a line for every N-th record (the first, N+1-th, ...)
  std::string preamble{};     // comment lines, each "# ...\n", atop every file
  uint64_t rotate_bytes = 0;  // see TelemetryFileOptions
  uint64_t rotate_rows = 0;
  bool zstd = false;
};

template <typename T, std::size_t Capacity = 1024>
class TelemetryWriter {
 public:
  // Opens the file and writes the header (throws std::system_error), then starts the thread.
  TelemetryWriter(const std::string& path, CsvFormat<T> format,
                  std::chrono::milliseconds poll_interval = std::chrono::milliseconds(10))
      : output_(path, TelemetryFileOptions{format.preamble, format.header, format.rotate_bytes,
                                           format.rotate_rows, format.zstd}),
        format_(std::move(format)),
        poll_interval_(poll_interval) {
    thread_ = std::thread([this] { run(); });
  }
  ~TelemetryWriter() { stop(); }
  TelemetryWriter(const TelemetryWriter&) = delete;
  TelemetryWriter& operator=(const TelemetryWriter&) = delete;
  TelemetryWriter(TelemetryWriter&&) = delete;
  TelemetryWriter& operator=(TelemetryWriter&&) = delete;

  // Control thread (the single producer). False when full; the record is dropped and counted.
  bool push(const T& record) noexcept {
    if (ring_.try_push(record)) return true;
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }

  // Writes everything queued, joins the thread. Idempotent; no push() after it.
  void stop() {
    if (!thread_.joinable()) return;
    stopping_.store(true, std::memory_order_release);
    thread_.join();
  }

  [[nodiscard]] uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  [[nodiscard]] uint64_t written() const noexcept { return output_.written(); }
  // Records that reached the writer but not the file: write errors, formatter exceptions.
  [[nodiscard]] uint64_t lost() const noexcept { return output_.lost(); }
  // Records left out by decimation (`every`).
  [[nodiscard]] uint64_t decimated() const noexcept { return decimated_.load(std::memory_order_relaxed); }
  // Whether a file's header could not be written.
  [[nodiscard]] bool header_failed() const noexcept { return output_.header_failed(); }
  // errno of the last failed write (0: none), for the message.
  [[nodiscard]] int last_error() const noexcept { return output_.last_error(); }
  // Files of the rotation so far (1 without rotation).
  [[nodiscard]] uint64_t files() const noexcept { return output_.files(); }
  // Records pushed and not yet taken by the writer (exact from the producer, whose pushes it counts).
  [[nodiscard]] std::size_t queued() const noexcept { return ring_.size(); }
  [[nodiscard]] const std::string& path() const noexcept { return output_.path(); }

 private:
  void run() {
    std::string line;
    for (;;) {
      // Read the flag before draining so records pushed before stop() are never left behind.
      const bool last_round = stopping_.load(std::memory_order_acquire);
      while (auto record = ring_.try_pop()) take(*record, line);
      output_.end_round();
      if (last_round) {
        output_.close();
        return;
      }
      std::this_thread::sleep_for(poll_interval_);
    }
  }

  void take(const T& record, std::string& line) {
    const bool row = taken_++ % format_.every == 0;
    line.clear();
    try {
      if (format_.observe) format_.observe(record);
      if (row) format_.line(record, line);
    } catch (...) {  // a formatter bug must not kill the writer thread (and the daemon with it)
      if (row)
        output_.count_lost();
      else
        decimated_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    if (!row) {
      decimated_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    line += '\n';
    output_.write_row(line);
  }

  SpscRing<T, Capacity> ring_;
  TelemetryOutput output_;
  CsvFormat<T> format_;
  std::chrono::milliseconds poll_interval_;
  uint64_t taken_ = 0;  // writer thread's
  std::atomic<uint64_t> dropped_{0};
  std::atomic<uint64_t> decimated_{0};
  std::atomic<bool> stopping_{false};
  std::thread thread_;
};

}  // namespace rispa::service
