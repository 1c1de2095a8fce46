#pragma once
// Telemetry leaves the control thread through push() (lock-free, never blocks, drops counted when
// the ring is full) and is written as CSV by a writer thread: the header, then one line per record
// produced by a formatter the daemon supplies. stop() (or the destructor) writes what is still
// queued, flushes and closes the file.
//
// The ring is stored inline (Capacity records): create the writer with std::make_unique before
// the loop is armed (and before mlockall), never on the control thread's stack.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <utility>

#include "rispa/service/spsc_ring.hpp"

namespace rispa::service {

// Non-template part: a buffered file with error accounting. Used by the writer thread only.
class CsvFile {
 public:
  // Creates or truncates `path`; throws std::system_error naming the path on failure.
  explicit CsvFile(const std::string& path);
  ~CsvFile();
  CsvFile(const CsvFile&) = delete;
  CsvFile& operator=(const CsvFile&) = delete;
  // Appends text (the caller adds the '\n'); false on a write error.
  bool write(const std::string& text) noexcept;
  bool flush() noexcept;
  [[nodiscard]] const std::string& path() const noexcept { return path_; }

 private:
  std::string path_;
  std::FILE* file_;
};

template <typename T>
struct CsvFormat {
  std::string header;                                    // column names, without '\n'
  std::function<void(const T& record, std::string& line)> line;  // appends one line, without '\n'
};

template <typename T, std::size_t Capacity = 1024>
class TelemetryWriter {
 public:
  // Opens the file and writes the header (throws std::system_error), then starts the thread.
  TelemetryWriter(const std::string& path, CsvFormat<T> format,
                  std::chrono::milliseconds poll_interval = std::chrono::milliseconds(10))
      : file_(path), format_(std::move(format)), poll_interval_(poll_interval) {
    if (!file_.write(format_.header + '\n')) ++write_errors_;
    thread_ = std::thread([this] { run(); });
  }
  ~TelemetryWriter() { stop(); }
  TelemetryWriter(const TelemetryWriter&) = delete;
  TelemetryWriter& operator=(const TelemetryWriter&) = delete;

  // Control thread (the single producer). False when full; the record is dropped and counted.
  bool push(const T& record) noexcept {
    if (ring_.try_push(record)) return true;
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }

  // Writes everything queued, flushes, joins the thread. Idempotent; no push() after it.
  void stop() {
    if (!thread_.joinable()) return;
    stopping_.store(true, std::memory_order_release);
    thread_.join();
  }

  [[nodiscard]] uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  [[nodiscard]] uint64_t written() const noexcept { return written_.load(std::memory_order_relaxed); }
  // Lines lost to I/O errors or formatter exceptions.
  [[nodiscard]] uint64_t write_errors() const noexcept { return write_errors_.load(std::memory_order_relaxed); }
  [[nodiscard]] const std::string& path() const noexcept { return file_.path(); }

 private:
  void run() {
    std::string line;
    for (;;) {
      // Read the flag before draining so records pushed before stop() are never left behind.
      const bool last_round = stopping_.load(std::memory_order_acquire);
      while (auto record = ring_.try_pop()) write_record(*record, line);
      if (!file_.flush()) ++write_errors_;
      if (last_round) return;
      std::this_thread::sleep_for(poll_interval_);
    }
  }

  void write_record(const T& record, std::string& line) {
    line.clear();
    try {
      format_.line(record, line);
    } catch (...) {  // a formatter bug must not kill the writer thread (and the daemon with it)
      ++write_errors_;
      return;
    }
    line += '\n';
    if (file_.write(line)) {
      written_.fetch_add(1, std::memory_order_relaxed);
    } else {
      ++write_errors_;
    }
  }

  SpscRing<T, Capacity> ring_;
  CsvFile file_;
  CsvFormat<T> format_;
  std::chrono::milliseconds poll_interval_;
  std::atomic<uint64_t> dropped_{0};
  std::atomic<uint64_t> written_{0};
  std::atomic<uint64_t> write_errors_{0};
  std::atomic<bool> stopping_{false};
  std::thread thread_;
};

}  // namespace rispa::service
