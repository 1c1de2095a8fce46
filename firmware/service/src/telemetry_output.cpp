#include "rispa/service/telemetry_output.hpp"

#include <zstd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <system_error>

#include "rispa/service/csv_file.hpp"

namespace rispa::service {

// A zstd stream (streaming API) into one CsvFile at a time: compressed bytes go out whenever the output
// buffer fills, and at flush/end.
class TelemetryOutput::Compressor {
 public:
  Compressor() : context_(ZSTD_createCCtx()), buffer_(ZSTD_CStreamOutSize()) {
    if (context_ == nullptr) throw std::system_error(ENOMEM, std::generic_category(), "zstd context");
    (void)ZSTD_CCtx_setParameter(context_, ZSTD_c_compressionLevel, 3);
    (void)ZSTD_CCtx_setParameter(context_, ZSTD_c_checksumFlag, 1);
  }
  ~Compressor() { ZSTD_freeCCtx(context_); }
  Compressor(const Compressor&) = delete;
  Compressor& operator=(const Compressor&) = delete;
  Compressor(Compressor&&) = delete;
  Compressor& operator=(Compressor&&) = delete;

  // A new frame for a new file (or after a failed one).
  void restart() noexcept { (void)ZSTD_CCtx_reset(context_, ZSTD_reset_session_only); }

  // False when compressing or writing failed (errno-like code in *error).
  bool put(CsvFile& file, std::string_view bytes, ZSTD_EndDirective mode, int* error) {
    ZSTD_inBuffer in{bytes.data(), bytes.size(), 0};
    for (;;) {
      ZSTD_outBuffer out{buffer_.data(), buffer_.size(), 0};
      const std::size_t remaining = ZSTD_compressStream2(context_, &out, &in, mode);
      if (ZSTD_isError(remaining) != 0U) {
        *error = EIO;
        return false;
      }
      if (out.pos > 0 && !file.write(std::string_view(buffer_.data(), out.pos))) {
        *error = file.last_error();
        return false;
      }
      const bool done = mode == ZSTD_e_continue ? in.pos == in.size : remaining == 0;
      if (done) return true;
    }
  }

 private:
  ZSTD_CCtx* context_;
  std::vector<char> buffer_;
};

std::string sequence_path(const std::string& path, uint64_t sequence) {
  if (sequence <= 1) return path;
  std::array<char, 32> tag{};
  std::snprintf(tag.data(), tag.size(), "-%04llu", static_cast<unsigned long long>(sequence));
  const std::size_t slash = path.rfind('/');
  const std::size_t name = slash == std::string::npos ? 0 : slash + 1;
  const std::size_t dot = path.find('.', name + 1);  // a leading dot is part of the name
  if (dot == std::string::npos) return path + tag.data();
  return path.substr(0, dot) + tag.data() + path.substr(dot);
}

TelemetryOutput::TelemetryOutput(std::string path, TelemetryFileOptions options)
    : path_(std::move(path)), options_(std::move(options)) {
  if (options_.zstd) compressor_ = std::make_unique<Compressor>();
  file_ = std::make_unique<CsvFile>(path_);  // the first file's failure is the caller's (refused start)
  sequence_ = 1;
  files_.store(1, std::memory_order_relaxed);
  if (!put(file_header(), true)) header_failed_.store(true, std::memory_order_relaxed);
}

// The preamble, with rotation the file's sequence number, the column names.
std::string TelemetryOutput::file_header() const {
  const bool rotating = options_.rotate_bytes != 0 || options_.rotate_rows != 0;
  return options_.preamble +
         (rotating ? "# file.sequence = " + std::to_string(sequence_) + '\n' : std::string()) +
         options_.header + '\n';
}

TelemetryOutput::~TelemetryOutput() { close(); }

void TelemetryOutput::fail(int error) {
  last_error_.store(error != 0 ? error : EIO, std::memory_order_relaxed);
}

bool TelemetryOutput::put(std::string_view bytes, bool flush) {
  if (!compressor_) {
    if (file_->write(bytes)) return true;
    fail(file_->last_error());
    return false;
  }
  if (broken_) return false;
  int error = 0;
  if (compressor_->put(*file_, bytes, flush ? ZSTD_e_flush : ZSTD_e_continue, &error)) return true;
  fail(error);
  broken_ = true;
  return false;
}

void TelemetryOutput::settle_pending(bool ok) {
  (ok ? written_ : lost_).fetch_add(pending_rows_, std::memory_order_relaxed);
  pending_rows_ = 0;
}

// The current file's rows are all accounted for and its stream ended.
void TelemetryOutput::finish_file() {
  if (!file_) return;
  if (compressor_) {
    int error = 0;
    const bool ok = !broken_ && compressor_->put(*file_, {}, ZSTD_e_end, &error);
    if (!ok && !broken_) fail(error);
    settle_pending(ok);
  }
  file_.reset();
}

void TelemetryOutput::open_next() {
  const uint64_t sequence = sequence_ + 1;
  try {
    file_ = std::make_unique<CsvFile>(sequence_path(path_, sequence));
  } catch (const std::system_error& error) {
    fail(error.code().value());  // the rows are lost until a later attempt opens it
    return;
  }
  sequence_ = sequence;
  files_.store(sequence, std::memory_order_relaxed);
  rows_in_file_ = 0;
  broken_ = false;
  if (compressor_) compressor_->restart();
  if (!put(file_header(), false)) header_failed_.store(true, std::memory_order_relaxed);
}

bool TelemetryOutput::rotation_due(std::size_t next_row_bytes) const {
  if (rows_in_file_ == 0) return false;
  if (options_.rotate_rows != 0 && rows_in_file_ >= options_.rotate_rows) return true;
  // A compressed file's size is known at its flushes: it rotates at the round after it reached the size.
  const auto size = static_cast<uint64_t>(file_->size()) + (compressor_ ? 0 : next_row_bytes);
  return options_.rotate_bytes != 0 && size > options_.rotate_bytes;
}

void TelemetryOutput::write_row(std::string_view row) {
  if (closed_) {
    count_lost();
    return;
  }
  if (file_ && rotation_due(row.size())) finish_file();
  if (!file_) open_next();
  if (!file_) {
    count_lost();
    return;
  }
  ++rows_in_file_;
  const bool ok = put(row, false);
  if (!compressor_) {
    (ok ? written_ : lost_).fetch_add(1, std::memory_order_relaxed);
  } else if (ok) {
    ++pending_rows_;
  } else {
    settle_pending(false);
    count_lost();
  }
}

void TelemetryOutput::end_round() {
  if (!compressor_ || !file_ || closed_ || pending_rows_ == 0) return;
  // A flush ends a zstd block: once a second keeps the blocks large (a crash loses at most that second).
  const auto now = std::chrono::steady_clock::now();
  if (now - last_flush_ < kFlushInterval) return;
  last_flush_ = now;
  settle_pending(put({}, true));
}

void TelemetryOutput::close() {
  if (closed_) return;
  finish_file();
  closed_ = true;
}

}  // namespace rispa::service
