#pragma once
// Telemetry leaves the control thread through push() (lock-free, never blocks, drops counted when
// the ring is full) and is written as CSV by a writer thread: the header, then one line per record
// produced by a formatter the daemon supplies. stop() (or the destructor) writes what is still
// queued and closes the file. Every record pushed ends up in exactly one of written(), lost() (the
// write failed or the formatter threw) or still queued(); dropped() counts those never queued.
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

namespace rispa::service {

// Non-template part: an unbuffered file with error accounting. Used by the writer thread only.
// Each line goes to the kernel in one write() loop, so a line counts as written only once the kernel
// took all of it (a buffered stream would count lines that a failing flush later loses).
class CsvFile {
 public:
  // Creates or truncates `path`; throws std::system_error naming the path on failure.
  explicit CsvFile(const std::string& path);
  ~CsvFile();
  CsvFile(const CsvFile&) = delete;
  CsvFile& operator=(const CsvFile&) = delete;
  // Appends text (the caller adds the '\n'); false on a write error (errno in last_error()). A
  // line cut short (disk full, file-size limit) is cut off again, so the file keeps whole lines.
  bool write(const std::string& text) noexcept;
  [[nodiscard]] const std::string& path() const noexcept { return path_; }
  // errno of the last failed write, 0 if none failed.
  [[nodiscard]] int last_error() const noexcept { return last_error_.load(std::memory_order_relaxed); }

 private:
  std::string path_;
  int fd_;
  int64_t size_ = 0;      // bytes of whole lines written
  bool stalled_ = false;  // a pipe that took nothing for a whole stall limit
  std::atomic<int> last_error_{0};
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
    if (!file_.write(format_.header + '\n')) header_failed_.store(true, std::memory_order_relaxed);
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

  // Writes everything queued, joins the thread. Idempotent; no push() after it.
  void stop() {
    if (!thread_.joinable()) return;
    stopping_.store(true, std::memory_order_release);
    thread_.join();
  }

  [[nodiscard]] uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  [[nodiscard]] uint64_t written() const noexcept { return written_.load(std::memory_order_relaxed); }
  // Records that reached the writer but not the file: write errors, formatter exceptions.
  [[nodiscard]] uint64_t lost() const noexcept { return lost_.load(std::memory_order_relaxed); }
  // Whether the header line could not be written.
  [[nodiscard]] bool header_failed() const noexcept { return header_failed_.load(std::memory_order_relaxed); }
  // errno of the last failed write (0: none), for the message.
  [[nodiscard]] int last_error() const noexcept { return file_.last_error(); }
  // Records pushed and not yet taken by the writer (exact from the producer, whose pushes it counts).
  [[nodiscard]] std::size_t queued() const noexcept { return ring_.size(); }
  [[nodiscard]] const std::string& path() const noexcept { return file_.path(); }

 private:
  void run() {
    std::string line;
    for (;;) {
      // Read the flag before draining so records pushed before stop() are never left behind.
      const bool last_round = stopping_.load(std::memory_order_acquire);
      while (auto record = ring_.try_pop()) write_record(*record, line);
      if (last_round) return;
      std::this_thread::sleep_for(poll_interval_);
    }
  }

  void write_record(const T& record, std::string& line) {
    line.clear();
    try {
      format_.line(record, line);
    } catch (...) {  // a formatter bug must not kill the writer thread (and the daemon with it)
      lost_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    line += '\n';
    (file_.write(line) ? written_ : lost_).fetch_add(1, std::memory_order_relaxed);
  }

  SpscRing<T, Capacity> ring_;
  CsvFile file_;
  CsvFormat<T> format_;
  std::chrono::milliseconds poll_interval_;
  std::atomic<uint64_t> dropped_{0};
  std::atomic<uint64_t> written_{0};
  std::atomic<uint64_t> lost_{0};
  std::atomic<bool> header_failed_{false};
  std::atomic<bool> stopping_{false};
  std::thread thread_;
};

}  // namespace rispa::service
