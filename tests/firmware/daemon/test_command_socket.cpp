// The command socket of the running binary (real time, simulated plant): every command, program
// switching without a restart, streamed set-points, malformed and oversized requests that never
// disturb the loop, and SIGTERM ending in the safe state.

#include <sys/stat.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <memory>
#include <system_error>
#include <thread>

#include <catch2/catch.hpp>

#include "process.hpp"
#include "rispa/service/command_client.hpp"

using namespace std::chrono_literals;
using nlohmann::json;

namespace {

json wait_for_state(rispa::service::CommandClient& client, const std::string& state,
                    std::chrono::milliseconds timeout = 3000ms) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  json status;
  do {
    status = client.request({{"cmd", "status"}});
    if (status.value("state", "") == state) return status;
    std::this_thread::sleep_for(20ms);
  } while (std::chrono::steady_clock::now() < end);
  FAIL("state stayed " << status.value("state", "?") << ", wanted " << state);
  return status;
}

}  // namespace

TEST_CASE("command socket: status, programs, stream, stop, arm, disarm, reset, bad requests", "[daemon][socket][e2e]") {
  rispa::testing::ScratchDir scratch;
  const std::string socket = scratch.file("rispad.sock");
  rispa::testing::Process rispad({RISPAD_PATH, "--config", std::string(RISPA_SOURCE_DIR) + "/config/sim.toml",
                                  "--socket", socket},
                                 scratch.file("rispad"));
  for (int i = 0; i < 300 && !std::filesystem::exists(socket); ++i) std::this_thread::sleep_for(10ms);
  REQUIRE(std::filesystem::exists(socket));
  struct stat info {};
  REQUIRE(::stat(socket.c_str(), &info) == 0);
  CHECK((info.st_mode & 0777) == 0660);

  // The file appears at bind(), a moment before listen(): retry the first connection.
  std::unique_ptr<rispa::service::CommandClient> connection;
  for (int i = 0; i < 300 && !connection; ++i) {
    try {
      connection = std::make_unique<rispa::service::CommandClient>(socket);
    } catch (const std::system_error&) {
      std::this_thread::sleep_for(10ms);
    }
  }
  REQUIRE(connection);
  rispa::service::CommandClient& client = *connection;
  json status = wait_for_state(client, "running");  // sim.toml arms its program at start
  CHECK(status["program"]["type"] == "peristalsis");
  CHECK(status["backend"] == "sim");
  CHECK(status.contains("rt"));
  const uint64_t ticks = status["ticks"].get<uint64_t>();

  // Malformed and unknown requests get an error reply and leave the loop running.
  const json bad = json::parse(client.request_line("{not json"));
  CHECK(bad["ok"] == false);
  CHECK(client.request({{"cmd", "launch"}})["ok"] == false);
  CHECK(client.request({{"cmd", "program"}, {"type", "peristalsis"}, {"frequency_hz", "fast"}})["ok"] == false);
  CHECK(client.request({{"cmd", "stream"}, {"z_mm", {1, 2}}})["ok"] == false);
  std::this_thread::sleep_for(100ms);
  status = client.request({{"cmd", "status"}});
  CHECK(status["state"] == "running");
  CHECK(status["ticks"].get<uint64_t>() > ticks);

  // A program switch while running: no restart, no state change.
  json reply = client.request({{"cmd", "program"}, {"type", "regulation"}, {"target_mm", {10}}, {"time_s", 1.0}});
  INFO(reply.dump());
  CHECK(reply["ok"] == true);
  CHECK(reply["switched"] == true);
  std::this_thread::sleep_for(200ms);
  status = client.request({{"cmd", "status"}});
  CHECK(status["program"]["type"] == "regulation");
  CHECK(status["state"] == "running");
  status = wait_for_state(client, "hold", 3000ms);  // the regulation ends after 1 s and holds
  CHECK(std::abs(status["position_mm"][0].get<double>() - 10.0) < 0.5);

  // Streamed set-points.
  reply = client.request({{"cmd", "stream"}, {"z_mm", {5}}, {"time_s", 0.3}});
  CHECK(reply["ok"] == true);
  std::this_thread::sleep_for(1500ms);
  status = client.request({{"cmd", "status"}});
  CHECK(status["state"] == "running");
  CHECK(status["program"]["type"] == "stream");
  for (std::size_t i = 0; i < 5; ++i) CHECK(std::abs(status["position_mm"][i].get<double>() - 5.0) < 0.5);

  // stop holds where the reference is; disarm vents; arm starts again; reset only from safe.
  CHECK(client.request({{"cmd", "stop"}})["ok"] == true);
  wait_for_state(client, "hold");
  CHECK(client.request({{"cmd", "disarm"}})["ok"] == true);
  status = wait_for_state(client, "idle");
  CHECK(status["valve_enable"] == false);
  CHECK(client.request({{"cmd", "reset"}})["ok"] == false);
  CHECK(client.request({{"cmd", "arm"}})["ok"] == true);
  wait_for_state(client, "running");
  const json stats = client.request({{"cmd", "stats"}});
  CHECK(stats["ticks"].get<uint64_t>() > 50);
  CHECK(stats.contains("latency_us"));
  CHECK(stats.contains("exec_us"));
  CHECK(stats.contains("overruns"));

  // An oversized request: error, connection closed; the daemon carries on.
  const std::string huge = R"({"cmd":"status","pad":")" + std::string(70000, 'x') + "\"}";
  {
    rispa::service::CommandClient big(socket);
    const json reply_big = json::parse(big.request_line(huge));
    CHECK(reply_big["ok"] == false);
  }
  rispa::service::CommandClient after(socket);
  CHECK(after.request({{"cmd", "status"}})["state"] == "running");

  // SIGTERM: vented, safe, exit 0.
  rispad.signal(SIGTERM);
  const int code = rispad.wait_for(5000ms);
  const std::string err = rispad.err();
  INFO(err);
  CHECK(code == 0);
  CHECK(err.find("fault signal: safe state, all channels vented") != std::string::npos);
  CHECK(err.find("ended in state safe") != std::string::npos);
}
