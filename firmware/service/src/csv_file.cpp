#include "rispa/service/csv_file.hpp"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <system_error>

namespace rispa::service {

namespace {

// How long one line may wait for a pipe (FIFO) to take it before it is lost. Regular files never
// wait here: O_NONBLOCK does not apply to them.
constexpr int kPipeStallLimitMs = 1000;

}  // namespace

// O_NONBLOCK: a FIFO without a reader fails at once (ENXIO) instead of blocking the start, and one
// whose reader stops reading cannot hold the writer thread (and with it the daemon's exit) forever.
CsvFile::CsvFile(const std::string& path)
    : path_(path), fd_(::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | O_NONBLOCK, 0666)) {
  if (fd_ < 0) throw std::system_error(errno, std::generic_category(), "telemetry file " + path);
}

CsvFile::~CsvFile() { ::close(fd_); }

bool CsvFile::write(std::string_view text) noexcept {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd_, text.data() + done, text.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else if (n < 0 && errno == EAGAIN && !stalled_) {
      // A full pipe: wait for its reader, once; a reader that stays away makes the following lines
      // fail at once (stalled_) until one gets through again.
      pollfd ready{fd_, POLLOUT, 0};
      if (::poll(&ready, 1, kPipeStallLimitMs) <= 0) stalled_ = true;
    } else {
      last_error_.store(n < 0 ? errno : EIO, std::memory_order_relaxed);
      // Cut the partial line off (a regular file; a pipe or device just refuses, harmlessly).
      if (done > 0 && ::ftruncate(fd_, size_) == 0) (void)::lseek(fd_, size_, SEEK_SET);
      return false;
    }
  }
  size_ += static_cast<int64_t>(done);
  stalled_ = false;
  return true;
}

}  // namespace rispa::service
