#pragma once
// The command socket's directory must be one that no other local user can write to: whoever can create
// entries there can bind the socket's name before rispad does (squat it) and answer rispactl in its place,
// e.g. report "safe" while the rig runs. rispad resolves its socket path through resolve_socket_path()
// before the server binds.

#include <sys/types.h>

#include <string>

namespace rispa::service {

// Where a per-user runtime path starts: $XDG_RUNTIME_DIR when it is set to an absolute path (pam_systemd's
// /run/user/<uid>, 0700), else the fallback /tmp/rispa-<uid>, created 0700 when missing.
struct RuntimeBase {
  std::string path;
  bool create_if_missing = false;  // the fallback only: $XDG_RUNTIME_DIR is the session's to create
};
RuntimeBase runtime_base_directory(const char* xdg_runtime_dir, uid_t uid);

// A configured path starting with "$XDG_RUNTIME_DIR/" is placed under `base` (the directories below it
// are created 0700 when missing, and the base is checked like the socket's directory); any other path is
// taken as it is. Then the socket's directory is checked (check_socket_directory). Returns the path to
// bind; throws std::runtime_error naming the directory and what is wrong with it.
std::string resolve_socket_path(const std::string& configured, const RuntimeBase& base);
// The same with runtime_base_directory(getenv("XDG_RUNTIME_DIR"), geteuid()).
std::string resolve_socket_path(const std::string& configured);

// Throws std::runtime_error unless `directory` is a directory (not a symbolic link) owned by this process's
// effective uid or by root, with no write permission for group or others.
void check_socket_directory(const std::string& directory);

}  // namespace rispa::service
