#pragma once
// Runs rispad as a child process for the end-to-end tests: arguments, extra environment, stdout
// and stderr captured in files, exit code (or -signal) returned.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "../../support/scratch_dir.hpp"
#include "../../support/text_file.hpp"

extern char** environ;

namespace rispa::testing {

class Process {
 public:
  Process(const std::vector<std::string>& args, const std::string& output_prefix,
          const std::vector<std::string>& extra_env = {})
      : out_path_(output_prefix + ".out"), err_path_(output_prefix + ".err") {
    std::vector<char*> argv;
    for (const auto& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
    argv.push_back(nullptr);
    std::vector<std::string> env_storage;
    for (char** e = environ; *e != nullptr; ++e) env_storage.emplace_back(*e);
    for (const auto& kv : extra_env) env_storage.push_back(kv);
    std::vector<char*> envp;
    for (auto& kv : env_storage) envp.push_back(kv.data());
    envp.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, out_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, err_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int rc = posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), envp.data());
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) throw std::runtime_error("posix_spawn " + args[0] + " failed");
  }
  ~Process() {
    if (!waited_) {
      ::kill(pid_, SIGKILL);
      (void)wait();
    }
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  void signal(int sig) const { ::kill(pid_, sig); }
  [[nodiscard]] pid_t pid() const noexcept { return pid_; }
  // Exit code, or -N when killed by signal N.
  int wait() {
    int status = 0;
    ::waitpid(pid_, &status, 0);
    waited_ = true;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
  }
  // True (and the exit code in `code`) once the process has ended; never blocks.
  bool try_wait(int& code) {
    int status = 0;
    if (waited_ || ::waitpid(pid_, &status, WNOHANG) != pid_) return false;
    waited_ = true;
    code = WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
    return true;
  }
  // Waits at most `timeout`; kills the process (and fails the wait) after it.
  int wait_for(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    int status = 0;
    while (std::chrono::steady_clock::now() < deadline) {
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        waited_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ::kill(pid_, SIGKILL);
    (void)wait();
    return -1000;
  }
  [[nodiscard]] std::string out() const { return read_file(out_path_); }
  [[nodiscard]] std::string err() const { return read_file(err_path_); }

 private:
  std::string out_path_;
  std::string err_path_;
  pid_t pid_ = -1;
  bool waited_ = false;
};

// Runs to completion and returns the exit code.
inline int run(const std::vector<std::string>& args, const std::string& output_prefix,
               std::string* out = nullptr, std::string* err = nullptr,
               std::chrono::milliseconds timeout = std::chrono::milliseconds(120000)) {
  Process process(args, output_prefix);
  const int code = process.wait_for(timeout);
  if (out != nullptr) *out = process.out();
  if (err != nullptr) *err = process.err();
  return code;
}

}  // namespace rispa::testing
