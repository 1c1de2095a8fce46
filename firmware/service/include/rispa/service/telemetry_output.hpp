#pragma once
// Where the telemetry writer's rows go: one file, or a sequence of files rotated by size or by rows, each
// starting with the same preamble (comment lines), its sequence number (`# file.sequence = n`, with rotation)
// and the column names; plain text or a
// zstd stream (zstdcat reads it, and a concatenation of the files' rows is the run's rows, in order). Used by
// the writer thread only; the counters are read by any thread.
//
// Accounting: a plain row counts as written once the kernel took all of it (CsvFile). A compressed row counts
// once the stream holding it was flushed to the file (end_round() once a second, rotation, close()); when a
// compressed write fails, the rows since the last flush are lost and so is the rest of that file, whose
// stream cannot resume mid-frame: the rows that follow are lost until the next file of the sequence starts a
// new frame.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace rispa::service {

class CsvFile;

struct TelemetryFileOptions {
  std::string preamble;       // comment lines, each "# ...\n", at the top of every file
  std::string header;         // column names, without '\n'
  uint64_t rotate_bytes = 0;  // a new file once the current one holds this many bytes (0: never)
  uint64_t rotate_rows = 0;   // a new file after this many rows (0: never)
  bool zstd = false;
};

// The path of file `sequence` (1-based): the first is `path` itself, the n-th has "-000n" inserted before
// the name's first extension ("run.csv.zst" -> "run-0002.csv.zst"), or appended without one.
[[nodiscard]] std::string sequence_path(const std::string& path, uint64_t sequence);

class TelemetryOutput {
 public:
  // Opens the first file and writes its header; throws std::system_error naming the path when it cannot
  // be created (a failed header write is header_failed(), not an exception).
  TelemetryOutput(std::string path, TelemetryFileOptions options);
  ~TelemetryOutput();
  TelemetryOutput(const TelemetryOutput&) = delete;
  TelemetryOutput& operator=(const TelemetryOutput&) = delete;
  TelemetryOutput(TelemetryOutput&&) = delete;
  TelemetryOutput& operator=(TelemetryOutput&&) = delete;

  // One row, with its '\n'.
  void write_row(std::string_view row);
  // A record that never became a row (the formatter failed).
  void count_lost() noexcept { lost_.fetch_add(1, std::memory_order_relaxed); }
  // The writer has nothing more queued for now: a compressed stream is flushed (everything so far decodes),
  // at most once per kFlushInterval.
  void end_round();
  // Ends the stream (zstd frame) and closes the file. Idempotent.
  void close();

  [[nodiscard]] uint64_t written() const noexcept { return written_.load(std::memory_order_relaxed); }
  [[nodiscard]] uint64_t lost() const noexcept { return lost_.load(std::memory_order_relaxed); }
  [[nodiscard]] bool header_failed() const noexcept { return header_failed_.load(std::memory_order_relaxed); }
  [[nodiscard]] int last_error() const noexcept { return last_error_.load(std::memory_order_relaxed); }
  [[nodiscard]] uint64_t files() const noexcept { return files_.load(std::memory_order_relaxed); }
  [[nodiscard]] const std::string& path() const noexcept { return path_; }

 private:
  class Compressor;
  static constexpr std::chrono::seconds kFlushInterval{1};

  [[nodiscard]] std::string file_header() const;
  void open_next();
  void finish_file();
  [[nodiscard]] bool rotation_due(std::size_t next_row_bytes) const;
  // Plain: the bytes to the file. Compressed: into the stream (flush: and out to the file). False on error.
  bool put(std::string_view bytes, bool flush);
  void settle_pending(bool ok);
  void fail(int error);

  std::string path_;
  TelemetryFileOptions options_;
  std::unique_ptr<CsvFile> file_;
  std::unique_ptr<Compressor> compressor_;
  uint64_t sequence_ = 0;
  uint64_t rows_in_file_ = 0;
  uint64_t pending_rows_ = 0;  // compressed rows not yet flushed
  bool broken_ = false;        // the current compressed file's stream failed
  bool closed_ = false;
  std::chrono::steady_clock::time_point last_flush_{};
  std::atomic<uint64_t> written_{0};
  std::atomic<uint64_t> lost_{0};
  std::atomic<bool> header_failed_{false};
  std::atomic<int> last_error_{0};
  std::atomic<uint64_t> files_{0};
};

}  // namespace rispa::service
