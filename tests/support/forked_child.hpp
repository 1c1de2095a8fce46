#pragma once
// Runs part of a test in a forked child, for what the test process would not survive (a signal's default
// action, std::terminate): the child writes its report to a pipe, the parent collects it and the exit status.

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <stdexcept>
#include <string>

namespace rispa::testing {

struct ChildOutcome {
  std::string report;  // everything the child wrote to its report descriptor
  int status = 0;      // as waitpid gives it
};

// `child(report_fd)` runs in the child and ends it with _exit; one that returns exits 127, unreported.
template <typename Child>
ChildOutcome run_in_forked_child(Child&& child) {
  std::array<int, 2> fds{};
  if (::pipe(fds.data()) != 0) throw std::runtime_error("run_in_forked_child: pipe failed");
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("run_in_forked_child: fork failed");
  if (pid == 0) {
    ::close(fds[0]);
    child(fds[1]);
    ::_exit(127);
  }
  ::close(fds[1]);
  ChildOutcome outcome;
  std::array<char, 512> buffer{};
  for (ssize_t n; (n = ::read(fds[0], buffer.data(), buffer.size())) > 0;)
    outcome.report.append(buffer.data(), static_cast<std::size_t>(n));
  ::close(fds[0]);
  if (::waitpid(pid, &outcome.status, 0) != pid)
    throw std::runtime_error("run_in_forked_child: waitpid failed");
  return outcome;
}

}  // namespace rispa::testing
