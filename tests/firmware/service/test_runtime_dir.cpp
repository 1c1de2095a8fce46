// The command socket's directory: a per-user runtime path, and no directory another user could have
// prepared (squatted) to bind the socket's name first.
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "../../support/skip.hpp"
#include "rispa/service/runtime_dir.hpp"
#include "test_helpers.hpp"

using rispa::service::check_socket_directory;
using rispa::service::resolve_socket_path;
using rispa::service::runtime_base_directory;
using rispa::service::RuntimeBase;

namespace {

constexpr uid_t kOtherUid = 4242;  // no account needed: only the directory's owner field matters

mode_t mode_of(const std::string& path) {
  struct stat st {};
  REQUIRE(::lstat(path.c_str(), &st) == 0);
  return st.st_mode & 07777;
}

std::string refusal(const std::string& socket_path, const RuntimeBase& base = {}) {
  try {
    (void)resolve_socket_path(socket_path, base);
  } catch (const std::runtime_error& error) {
    return error.what();
  }
  return "(accepted)";
}

void give_to_another_user(const std::string& path) {
  if (::geteuid() != 0) rispa::testing::skip_test("chown to another uid needs root");
  REQUIRE(::chown(path.c_str(), kOtherUid, kOtherUid) == 0);
}

}  // namespace

TEST_CASE("Socket directory: a private directory of this user is accepted as configured",
          "[service][socket]") {
  rispa::testing::ScratchDir dir;  // mkdtemp: 0700, ours
  const std::string path = dir.file("rispad.sock");
  CHECK(resolve_socket_path(path, {}) == path);
  REQUIRE(::chmod(dir.path().c_str(), 0750) == 0);  // systemd's RuntimeDirectoryMode=0750 for /run/rispa
  CHECK(resolve_socket_path(path, {}) == path);
}

TEST_CASE("Socket directory: world- or group-writable directories are refused, /tmp itself too",
          "[service][socket]") {
  rispa::testing::ScratchDir dir;
  const std::string path = dir.file("rispad.sock");
  REQUIRE(::chmod(dir.path().c_str(), 0777) == 0);
  const std::string message = refusal(path);
  CHECK_THAT(message, Catch::Contains("command socket directory " + dir.path() + " refused"));
  CHECK_THAT(message, Catch::Contains("mode 0777 lets group or others create the socket's name first"));
  REQUIRE(::chmod(dir.path().c_str(), 0770) == 0);
  CHECK_THAT(refusal(path), Catch::Contains("mode 0770"));
  // The old simulation default: /tmp is root's but writable by every user (sticky or not).
  CHECK_THAT(refusal("/tmp/rispad-sim.sock"),
             Catch::Contains("command socket directory /tmp refused: mode 1777"));
}

TEST_CASE("Socket directory: a directory owned by another user is refused", "[service][socket]") {
  rispa::testing::ScratchDir dir;
  const std::string squatted = dir.file("squatted");
  REQUIRE(::mkdir(squatted.c_str(), 0755) == 0);
  give_to_another_user(squatted);
  const std::string message = refusal(squatted + "/rispad.sock");
  CHECK_THAT(message,
             Catch::Contains("command socket directory " + squatted + " refused: owned by uid 4242"));
  CHECK_THAT(message, Catch::Contains("another user may have created it"));
}

TEST_CASE("Socket directory: a symbolic link, a file or a missing directory is refused",
          "[service][socket]") {
  rispa::testing::ScratchDir dir;
  const std::string link = dir.file("link");
  std::filesystem::create_directory_symlink(dir.path(), link);
  CHECK_THAT(refusal(link + "/rispad.sock"), Catch::Contains("refused: it is a symbolic link"));
  { std::ofstream(dir.file("file")) << "x"; }
  CHECK_THAT(refusal(dir.file("file") + "/rispad.sock"), Catch::Contains("refused: it is not a directory"));
  CHECK_THAT(refusal(dir.file("missing") + "/rispad.sock"), Catch::Contains("does not exist"));
}

TEST_CASE("Socket directory: $XDG_RUNTIME_DIR, else /tmp/rispa-<uid>", "[service][socket]") {
  CHECK(runtime_base_directory("/run/user/1000", 1000).path == "/run/user/1000");
  CHECK_FALSE(runtime_base_directory("/run/user/1000", 1000).create_if_missing);
  for (const char* unusable : {static_cast<const char*>(nullptr), "", "relative/dir"}) {
    const RuntimeBase fallback = runtime_base_directory(unusable, 1000);
    CHECK(fallback.path == "/tmp/rispa-1000");
    CHECK(fallback.create_if_missing);
  }
}

TEST_CASE("Socket directory: the per-user path is created private, a squatted one refused",
          "[service][socket]") {
  rispa::testing::ScratchDir dir;
  const RuntimeBase base{dir.file("rispa-1000"), true};  // stands for /tmp/rispa-<uid>
  const std::string socket = "$XDG_RUNTIME_DIR/rispa/rispad-sim.sock";
  CHECK(resolve_socket_path(socket, base) == base.path + "/rispa/rispad-sim.sock");
  CHECK(mode_of(base.path) == 0700);
  CHECK(mode_of(base.path + "/rispa") == 0700);
  CHECK(resolve_socket_path(socket, base) == base.path + "/rispa/rispad-sim.sock");  // again: it exists now

  // Someone else made the fallback directory first, or left it open: refused, never used.
  REQUIRE(::chmod(base.path.c_str(), 0777) == 0);
  CHECK_THAT(refusal(socket, base),
             Catch::Contains("command socket directory " + base.path + " refused: mode 0777"));
  REQUIRE(::chmod(base.path.c_str(), 0700) == 0);
  REQUIRE(::chmod((base.path + "/rispa").c_str(), 0777) == 0);
  CHECK_THAT(refusal(socket, base), Catch::Contains(base.path + "/rispa refused: mode 0777"));
  REQUIRE(::chmod((base.path + "/rispa").c_str(), 0700) == 0);
  give_to_another_user(base.path);
  CHECK_THAT(refusal(socket, base), Catch::Contains(base.path + " refused: owned by uid 4242"));

  // $XDG_RUNTIME_DIR itself is never created: it is the login session's.
  CHECK_THAT(refusal(socket, {dir.file("no-session"), false}), Catch::Contains("does not exist"));
}
