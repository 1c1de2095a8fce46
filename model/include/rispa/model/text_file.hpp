#pragma once
// Reading a text file that a user named (a trajectory CSV: in the configuration or in a socket
// request) without letting the file wedge or flood the reader. open_regular_file() refuses anything
// but a regular file before a read could block (a FIFO, a device such as /dev/zero, a directory, a
// socket) and opens with O_NONBLOCK | O_CLOEXEC | O_NOCTTY; LineReader reads it line by line within
// FileLimits (bytes actually read: /proc files report size 0; time for the whole read and the work
// between reads). Errors are FileError "PATH: problem" or "PATH:LINE: problem", the path cut to a
// bounded length, and never quote the file's contents.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace rispa::model {

struct FileLimits {
  // 4.5 h at 50 Hz with t and 5 positions is 810 000 rows of about 50 bytes (ms and µm): 40 MB.
  // (rispad's [program] trajectory_max_mib sets its own: the file is streamed there.)
  std::uint64_t max_bytes = std::uint64_t{64} << 20;
  std::chrono::milliseconds max_time{20000};
};

class FileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An open file descriptor, closed by the destructor.
class FileDescriptor {
 public:
  explicit FileDescriptor(int fd) noexcept : fd_(fd) {}
  ~FileDescriptor();
  FileDescriptor(FileDescriptor&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }
  FileDescriptor& operator=(FileDescriptor&&) = delete;
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  [[nodiscard]] int get() const noexcept { return fd_; }

 private:
  int fd_;
};

// What identifies a file's contents for a reader that comes back to it: a change in place (a write, a
// truncation) changes the size or the modification time.
struct FileIdentity {
  std::uint64_t device = 0;
  std::uint64_t inode = 0;
  std::uint64_t size_bytes = 0;
  std::int64_t modified_ns = 0;
  bool operator==(const FileIdentity&) const = default;
};

// Opens `path` for reading: a regular file of at most limits.max_bytes (by its size now; LineReader
// also counts what it reads). Throws FileError.
[[nodiscard]] FileDescriptor open_regular_file(const std::string& path, const FileLimits& limits);

class LineReader {
 public:
  // Opens with open_regular_file(); the time limit starts now.
  LineReader(const std::string& path, const FileLimits& limits);

  // The next line without its '\n' (false at the end). Throws FileError on a read error or past a limit.
  bool next(std::string& line);
  // The number of the line next() returned last (1-based).
  [[nodiscard]] std::size_t line_number() const noexcept { return line_; }
  // The path as messages show it (bounded).
  [[nodiscard]] const std::string& shown_path() const noexcept { return shown_path_; }
  // Throws FileError "PATH:LINE: problem".
  [[noreturn]] void fail(const std::string& problem) const;
  // The open file's identity now (throws FileError when fstat fails).
  [[nodiscard]] FileIdentity identity() const;
  // From now on every read first checks that the file still is `expected` (else "changed since it was
  // checked").
  void expect(const FileIdentity& expected) {
    expected_ = expected;
    checks_identity_ = true;
  }
  // The time limit starts again now: a reader that reads a little now and then (a file streamed over hours)
  // limits each burst of reads rather than the whole.
  void restart_clock() { deadline_ = std::chrono::steady_clock::now() + limits_.max_time; }

 private:
  bool fill();  // reads one chunk; false at the end of the file

  FileDescriptor fd_;
  std::string shown_path_;
  FileLimits limits_;
  std::chrono::steady_clock::time_point deadline_;
  std::string buffer_;
  std::size_t start_ = 0;  // of the unread part of buffer_
  std::uint64_t bytes_read_ = 0;
  std::size_t line_ = 0;
  bool end_ = false;
  FileIdentity expected_;
  bool checks_identity_ = false;
};

}  // namespace rispa::model
