// rispad resolves its command socket through service::resolve_socket_path (runtime_dir.hpp): sim.toml's
// per-user default lands in $XDG_RUNTIME_DIR/rispa/, and a directory another user could have prepared is
// refused before anything binds there.

#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

#include "process.hpp"
#include "sim_config.hpp"

using namespace std::chrono_literals;

namespace {

using rispa::testing::kSimConfig;

}  // namespace

TEST_CASE("rispad refuses a command socket directory others can write to", "[daemon][socket][e2e]") {
  rispa::testing::ScratchDir scratch;
  const std::string open_dir = scratch.file("open");
  REQUIRE(::mkdir(open_dir.c_str(), 0700) == 0);
  REQUIRE(::chmod(open_dir.c_str(), 0777) == 0);
  std::string err;
  const int code = rispa::testing::run({RISPAD_PATH, "--config", kSimConfig, "--virtual-time", "--duration",
                                        "1", "--socket", open_dir + "/rispad.sock"},
                                       scratch.file("open"), nullptr, &err);
  INFO(err);
  CHECK(code == 1);
  CHECK_THAT(err, Catch::Contains("command socket directory " + open_dir + " refused: mode 0777"));
  CHECK(std::filesystem::is_empty(open_dir));  // nothing was bound there
}

TEST_CASE("sim.toml's command socket is per user, under $XDG_RUNTIME_DIR/rispa", "[daemon][socket][e2e]") {
  rispa::testing::ScratchDir scratch;
  const std::string runtime_dir = scratch.file("xdg");
  REQUIRE(::mkdir(runtime_dir.c_str(), 0700) == 0);
  ::unsetenv("XDG_RUNTIME_DIR");  // the child gets exactly the one below
  rispa::testing::Process rispad({RISPAD_PATH, "--config", kSimConfig, "--duration", "5"},
                                 scratch.file("rispad"), {"XDG_RUNTIME_DIR=" + runtime_dir});
  const std::string socket = runtime_dir + "/rispa/rispad-sim.sock";
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (!std::filesystem::is_socket(socket) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(10ms);
  }
  CHECK(std::filesystem::is_socket(socket));
  struct stat st {};
  REQUIRE(::stat((runtime_dir + "/rispa").c_str(), &st) == 0);
  CHECK((st.st_mode & 07777) == 0700);
  rispad.signal(SIGTERM);
  INFO(rispad.err());
  CHECK(rispad.wait_for(10s) == 0);
}
