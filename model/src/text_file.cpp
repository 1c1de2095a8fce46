#include "rispa/model/text_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "rispa/config/bounded_text.hpp"

namespace rispa::model {
namespace {

constexpr std::size_t kChunkBytes = std::size_t{64} * 1024;

std::string shown(const std::string& path) { return config::bounded(path, config::kMaxQuotedPathBytes); }

[[noreturn]] void fail(const std::string& path, const std::string& problem) {
  throw FileError(shown(path) + ": " + problem);
}

const char* kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

void check_regular(const std::string& path, const struct stat& st, const FileLimits& limits) {
  if (!S_ISREG(st.st_mode)) fail(path, std::string("is ") + kind_of(st.st_mode) + ", not a regular file");
  if (static_cast<std::uint64_t>(st.st_size) > limits.max_bytes) {
    fail(path, "is larger than the limit of " + std::to_string(limits.max_bytes) + " bytes");
  }
}

}  // namespace

FileDescriptor::~FileDescriptor() {
  if (fd_ >= 0) ::close(fd_);
}

FileDescriptor open_regular_file(const std::string& path, const FileLimits& limits) {
  // stat() first: opening a device or a FIFO can itself have effects; fstat() after open() checks
  // what was opened (the path may have changed in between).
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) fail(path, std::string("cannot open: ") + std::strerror(errno));
  check_regular(path, st, limits);
  FileDescriptor fd(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY));
  if (fd.get() < 0) fail(path, std::string("cannot open: ") + std::strerror(errno));
  if (::fstat(fd.get(), &st) != 0) fail(path, std::string("cannot open: ") + std::strerror(errno));
  check_regular(path, st, limits);
  return fd;
}

LineReader::LineReader(const std::string& path, const FileLimits& limits)
    : fd_(open_regular_file(path, limits)),
      shown_path_(shown(path)),
      limits_(limits),
      deadline_(std::chrono::steady_clock::now() + limits.max_time) {}

void LineReader::fail(const std::string& problem) const {
  throw FileError(shown_path_ + ":" + std::to_string(line_) + ": " + problem);
}

FileIdentity LineReader::identity() const {
  struct stat st {};
  if (::fstat(fd_.get(), &st) != 0) fail(std::string("cannot stat: ") + std::strerror(errno));
  return FileIdentity{static_cast<std::uint64_t>(st.st_dev), static_cast<std::uint64_t>(st.st_ino),
                      static_cast<std::uint64_t>(st.st_size),
                      static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec};
}

bool LineReader::fill() {
  if (end_) return false;
  if (std::chrono::steady_clock::now() > deadline_) {
    fail("reading took longer than the limit of " + std::to_string(limits_.max_time.count()) + " ms");
  }
  if (checks_identity_ && !(identity() == expected_)) fail("the file changed since it was checked");
  buffer_.erase(0, start_);
  start_ = 0;
  const std::size_t old_size = buffer_.size();
  buffer_.resize(old_size + kChunkBytes);
  ssize_t n = -1;
  do {
    n = ::read(fd_.get(), buffer_.data() + old_size, kChunkBytes);
  } while (n < 0 && errno == EINTR);
  if (n < 0) {
    const int error = errno;
    buffer_.resize(old_size);
    fail(std::string("read error: ") + std::strerror(error));
  }
  buffer_.resize(old_size + static_cast<std::size_t>(n));
  bytes_read_ += static_cast<std::uint64_t>(n);
  if (bytes_read_ > limits_.max_bytes) {
    fail("the file is larger than the limit of " + std::to_string(limits_.max_bytes) + " bytes");
  }
  end_ = n == 0;
  return !end_;
}

bool LineReader::next(std::string& line) {
  std::size_t searched = 0;  // bytes after start_ already searched (a long line spans several chunks)
  for (;;) {
    const std::size_t newline = buffer_.find('\n', start_ + searched);
    if (newline != std::string::npos) {
      line.assign(buffer_, start_, newline - start_);
      start_ = newline + 1;
      ++line_;
      return true;
    }
    searched = buffer_.size() - start_;
    if (!fill()) break;  // fill() keeps the unread bytes, now from start_ = 0
  }
  if (start_ == buffer_.size()) return false;
  line.assign(buffer_, start_, std::string::npos);  // a last line without '\n'
  start_ = buffer_.size();
  ++line_;
  return true;
}

}  // namespace rispa::model
