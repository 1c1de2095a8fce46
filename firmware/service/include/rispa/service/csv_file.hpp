#pragma once
// An unbuffered telemetry file with error accounting (TelemetryOutput's, on the writer thread).

#include <atomic>
#include <cstdint>
#include <string>
#include <string_view>

namespace rispa::service {

// Each line goes to the kernel in one write() loop, so a line counts as written only once the kernel
// took all of it (a buffered stream would count lines that a failing flush later loses).
class CsvFile {
 public:
  // Creates or truncates `path`; throws std::system_error naming the path on failure.
  explicit CsvFile(const std::string& path);
  ~CsvFile();
  CsvFile(const CsvFile&) = delete;
  CsvFile& operator=(const CsvFile&) = delete;
  CsvFile(CsvFile&&) = delete;
  CsvFile& operator=(CsvFile&&) = delete;
  // Appends text (the caller adds the '\n'); false on a write error (errno in last_error()). A
  // line cut short (disk full, file-size limit) is cut off again, so the file keeps whole lines.
  bool write(std::string_view text) noexcept;
  [[nodiscard]] const std::string& path() const noexcept { return path_; }
  // Bytes of whole writes in the file.
  [[nodiscard]] int64_t size() const noexcept { return size_; }
  // errno of the last failed write, 0 if none failed.
  [[nodiscard]] int last_error() const noexcept { return last_error_.load(std::memory_order_relaxed); }

 private:
  std::string path_;
  int fd_;
  int64_t size_ = 0;      // bytes of whole lines written
  bool stalled_ = false;  // a pipe that took nothing for a whole stall limit
  std::atomic<int> last_error_{0};
};

}  // namespace rispa::service
