#include "rispa/service/runtime_dir.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string_view>
#include <system_error>

namespace rispa::service {
namespace {

constexpr std::string_view kRuntimeVariable = "$XDG_RUNTIME_DIR/";

std::string parent_of(const std::string& path) {
  const auto slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

std::string octal_mode(mode_t mode) {
  std::array<char, 8> text{};
  std::snprintf(text.data(), text.size(), "%04o", static_cast<unsigned>(mode & 07777));
  return text.data();
}

// mkdir 0700 when missing; an existing entry (even one made by someone else just now) is left for
// check_socket_directory to judge.
void make_private_directory(const std::string& directory) {
  if (::mkdir(directory.c_str(), 0700) != 0 && errno != EEXIST) {
    throw std::system_error(errno, std::generic_category(), "creating command socket directory " + directory);
  }
}

// Every directory from below `base` down to `directory` (which lies inside it).
void make_private_directories(const std::string& base, const std::string& directory) {
  for (auto slash = directory.find('/', base.size() + 1); slash != std::string::npos;
       slash = directory.find('/', slash + 1)) {
    make_private_directory(directory.substr(0, slash));
  }
  if (directory.size() > base.size()) make_private_directory(directory);
}

}  // namespace

RuntimeBase runtime_base_directory(const char* xdg_runtime_dir, uid_t uid) {
  // The XDG base directory specification: a relative value is invalid and is ignored.
  if (xdg_runtime_dir != nullptr && xdg_runtime_dir[0] == '/') return {xdg_runtime_dir, false};
  return {"/tmp/rispa-" + std::to_string(uid), true};
}

void check_socket_directory(const std::string& directory) {
  struct stat st {};
  if (::lstat(directory.c_str(), &st) != 0) {
    if (errno == ENOENT)
      throw std::runtime_error("command socket directory " + directory + " does not exist");
    throw std::system_error(errno, std::generic_category(), "command socket directory " + directory);
  }
  const std::string refused = "command socket directory " + directory + " refused: ";
  if (S_ISLNK(st.st_mode)) throw std::runtime_error(refused + "it is a symbolic link");
  if (!S_ISDIR(st.st_mode)) throw std::runtime_error(refused + "it is not a directory");
  const uid_t self = ::geteuid();
  if (st.st_uid != self && st.st_uid != 0) {
    throw std::runtime_error(refused + "owned by uid " + std::to_string(st.st_uid) +
                             ", not by rispad's uid " + std::to_string(self) +
                             " or root (another user may have created it to take the "
                             "socket's name: remove it or configure another path)");
  }
  if ((st.st_mode & (S_IWGRP | S_IWOTH)) != 0) {
    throw std::runtime_error(refused + "mode " + octal_mode(st.st_mode) +
                             " lets group or others create the socket's name first (use a directory only its "
                             "owner can write, e.g. mode 0700)");
  }
}

std::string resolve_socket_path(const std::string& configured, const RuntimeBase& base) {
  if (!configured.starts_with(kRuntimeVariable)) {
    check_socket_directory(parent_of(configured));
    return configured;
  }
  std::string path = base.path + "/" + configured.substr(kRuntimeVariable.size());
  if (base.create_if_missing) make_private_directory(base.path);
  check_socket_directory(base.path);
  const std::string directory = parent_of(path);
  make_private_directories(base.path, directory);
  check_socket_directory(directory);
  return path;
}

std::string resolve_socket_path(const std::string& configured) {
  return resolve_socket_path(configured, runtime_base_directory(std::getenv("XDG_RUNTIME_DIR"), ::geteuid()));
}

}  // namespace rispa::service
