// The command socket of the running binary (real time, simulated plant): every command, program
// switching without a restart, streamed set-points, malformed and oversized requests that never
// disturb the loop, and SIGTERM ending in the safe state.

#include <sys/stat.h>
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <future>
#include <memory>
#include <system_error>
#include <thread>

#include "adversary_clients.hpp"
#include "process.hpp"
#include "rispa/service/command_client.hpp"
#include "rispactl_run.hpp"
#include "rispad_instance.hpp"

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

long resident_kib(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

// A trajectory of `duration_s` at 50 Hz for 5 HCS: its plan takes a while to build.
std::string write_long_trajectory(const std::string& path, double duration_s) {
  std::ofstream out(path);
  out.precision(10);  // times past 10,000 s keep their 20 ms steps
  out << "t,z1,z2,z3,z4,z5\n";
  for (int k = 0; k * 0.02 <= duration_s; ++k) {
    const double z = 10.0 + 5.0 * std::sin(0.05 * k * 0.02);
    out << k * 0.02 << ',' << z << ',' << z << ',' << z << ',' << z << ',' << z << '\n';
  }
  return path;
}

}  // namespace

TEST_CASE("command socket: status, programs, stream, stop, arm, disarm, reset, bad requests",
          "[daemon][socket][e2e]") {
  rispa::testing::ScratchDir scratch;
  const std::string socket = scratch.file("rispad.sock");
  rispa::testing::Process rispad(
      {RISPAD_PATH, "--config", std::string(RISPA_SOURCE_DIR) + "/config/sim.toml", "--socket", socket},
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
  // The machine's readiness lines (rispad --check-rt without the measurement), each with its verdict.
  const json& readiness = status["rt"]["readiness"];
  REQUIRE(readiness["checks"].size() == 7);
  CHECK(readiness["checks"][0]["check"] == "preemption");
  for (const auto& line : readiness["checks"]) {
    const std::string verdict = line["verdict"];
    CHECK((verdict == "pass" || verdict == "warn" || verdict == "fail"));
  }
  const uint64_t ticks = status["ticks"].get<uint64_t>();

  // Malformed and unknown requests get an error reply and leave the loop running.
  const json bad = json::parse(client.request_line("{not json"));
  CHECK(bad["ok"] == false);
  CHECK(client.request({{"cmd", "launch"}})["ok"] == false);
  CHECK(client.request({{"cmd", "program"}, {"type", "peristalsis"}, {"frequency_hz", "fast"}})["ok"] ==
        false);
  CHECK(client.request({{"cmd", "stream"}, {"z_mm", {1, 2}}})["ok"] == false);
  std::this_thread::sleep_for(100ms);
  status = client.request({{"cmd", "status"}});
  CHECK(status["state"] == "running");
  CHECK(status["ticks"].get<uint64_t>() > ticks);

  // A program switch while running: no restart, no state change.
  json reply =
      client.request({{"cmd", "program"}, {"type", "regulation"}, {"target_mm", {10}}, {"time_s", 1.0}});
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
  // One number for all HCS, as `rispactl stream z_mm=7` sends it.
  reply = client.request({{"cmd", "stream"}, {"z_mm", 7}, {"time_s", 0.3}});
  CHECK(reply["ok"] == true);
  CHECK(reply["z_mm"] == nlohmann::json(std::vector<double>(5, 7.0)));
  CHECK(client.request({{"cmd", "stream"}, {"z_mm", "7"}})["error"] == "z_mm holds numbers (mm)");
  std::this_thread::sleep_for(1500ms);
  status = client.request({{"cmd", "status"}});
  for (std::size_t i = 0; i < 5; ++i) CHECK(std::abs(status["position_mm"][i].get<double>() - 7.0) < 0.5);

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

TEST_CASE("command socket: the operator's stop and disarm get through adversarial clients",
          "[daemon][socket][e2e]") {
  rispa::testing::ScratchDir scratch;
  rispa::testing::RispadInstance instance(scratch, "rispad");
  const std::string& socket = instance.socket();
  rispa::service::CommandClient* client = &instance.client();
  rispa::testing::Process& rispad = instance.process();
  wait_for_state(*client, "running");

  // A trajectory path that is a FIFO: refused at once (it blocked the socket thread for ever), as
  // are /dev/zero (read without bound) and a directory.
  const std::string fifo = scratch.file("trajectory.fifo");
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  for (const auto& [file, why] :
       {std::pair{fifo, "is a FIFO, not a regular file"},
        std::pair{std::string("/dev/zero"), "is a character device, not a regular file"},
        std::pair{scratch.path(), "is a directory, not a regular file"}}) {
    const json reply = client->request({{"cmd", "program"}, {"type", "trajectory"}, {"file", file}});
    INFO(reply.dump());
    CHECK(reply["ok"] == false);
    CHECK(reply["error"] == file + ": " + why);
  }

  // A long build in flight, a client flooding requests without reading, 16 idle clients.
  const std::string long_csv = write_long_trajectory(
      scratch.file("long.csv"), 4 * 3600.0);  // checked whole before it is built: about 1 s
  rispa::service::CommandClient builder(socket, 60000ms);
  rispa::testing::RawConnection flooder(socket);
  std::vector<std::unique_ptr<rispa::testing::RawConnection>> idle;
  for (int i = 0; i < 16; ++i) idle.push_back(std::make_unique<rispa::testing::RawConnection>(socket));
  const long rss_before_kib = resident_kib(rispad.pid());
  const std::size_t flooded = flooder.flood(std::size_t{1} << 20);
  std::this_thread::sleep_for(200ms);
  const long rss_after_kib = resident_kib(rispad.pid());
  WARN("1 MB unread flood: " << flooded << " bytes taken, rispad RSS " << rss_before_kib << " -> "
                             << rss_after_kib << " KiB");
  CHECK(rss_after_kib - rss_before_kib < 20 * 1024);

  auto build = std::async(std::launch::async, [&] {
    return builder.request({{"cmd", "program"}, {"type", "trajectory"}, {"file", long_csv}});
  });
  // The stop must land inside the build: after the request is read (a send on a connected socket, well
  // within this wait) and before the file's check ends. With the 100 ms this waited, plus rispactl's start,
  // a fast normal build once finished first (the reply was ok, switched).
  std::this_thread::sleep_for(30ms);
  // Each time includes starting a rispactl process (up to a second for an ASan build on a loaded 2-core
  // machine); a socket the adversaries had blocked would answer only after rispactl's 5 s timeout.
  constexpr auto kOperatorReplyBound = 2000ms;
  const rispa::testing::Ctl stop =
      rispa::testing::rispactl(socket, "--timeout-ms 3000 stop", scratch.file("stop.out"));
  INFO("rispactl stop: " << stop.out);
  CHECK(stop.code == 0);
  CHECK(stop.took < kOperatorReplyBound);
  CHECK(json::parse(stop.out)["state"] == "hold");
  const json built = build.get();
  INFO(built.dump());
  // The stop came while the program was being built: the build is dropped, the rig stays held.
  CHECK(built["ok"] == false);
  CHECK(built["error"].get<std::string>().rfind("cancelled", 0) == 0);
  std::this_thread::sleep_for(300ms);
  const rispa::testing::Ctl status =
      rispa::testing::rispactl(socket, "--timeout-ms 3000 status", scratch.file("status.out"));
  CHECK(status.code == 0);
  CHECK(status.took < kOperatorReplyBound);
  CHECK(json::parse(status.out)["state"] == "hold");
  const rispa::testing::Ctl disarm =
      rispa::testing::rispactl(socket, "--timeout-ms 3000 disarm", scratch.file("disarm.out"));
  INFO("rispactl disarm: " << disarm.out);
  CHECK(disarm.code == 0);
  CHECK(disarm.took < kOperatorReplyBound);
  WARN("with the adversaries connected: rispactl stop "
       << stop.took.count() << " ms (during a build), status " << status.took.count() << " ms, disarm "
       << disarm.took.count() << " ms");

  rispad.signal(SIGTERM);
  CHECK(rispad.wait_for(5000ms) == 0);
}

TEST_CASE("command socket: error replies name what and where, bounded, never quoting a file",
          "[daemon][socket][e2e]") {
  rispa::testing::ScratchDir scratch;
  rispa::testing::RispadInstance instance(scratch, "rispad");
  rispa::service::CommandClient* client = &instance.client();
  rispa::testing::Process& rispad = instance.process();
  const auto error_of = [&](const json& request) {
    const json reply = client->request(request);
    INFO(request.dump().substr(0, 200) << " -> " << reply.dump());
    CHECK(reply["ok"] == false);
    const std::string error = reply.value("error", "");
    CHECK(error.size() < 400);
    CHECK(error.find("json.exception") == std::string::npos);
    return error;
  };
  const auto trajectory = [](const std::string& file) {
    return json{{"cmd", "program"}, {"type", "trajectory"}, {"file", file}};
  };

  // A file's contents: "t: 'root' is not a number" read /etc/passwd through the daemon.
  const std::string secret_file =
      scratch.write("secret.csv", "root,x,0,0,root,bash\n0,1,2,3,4,5\n1,hunter2,2,3,4,5\n");
  const std::string secret = error_of(trajectory(secret_file));
  CHECK(secret == secret_file + ":3: z1: not a number");
  const std::string passwd = error_of(trajectory("/etc/passwd"));
  CHECK(passwd.rfind("/etc/passwd:1: ", 0) == 0);
  CHECK(passwd.find("root") == std::string::npos);
  // A directory was ":0: read error".
  CHECK(error_of(trajectory(scratch.path())) == scratch.path() + ": is a directory, not a regular file");
  // A long path, a long key: quoted bounded.
  CHECK_THAT(error_of(trajectory("/nonexistent/" + std::string(30000, 'p'))),
             Catch::StartsWith("/nonexistent/ppp") && Catch::Contains("\u2026: cannot open"));
  CHECK_THAT(
      error_of({{"cmd", "program"}, {"type", "preset"}, {"name", "normal"}, {std::string(60000, 'k'), 1}}),
      Catch::Contains("key 'program.kkk") && Catch::EndsWith("\u2026': unknown key"));
  CHECK(error_of({{"cmd", "stream"}, {"z_mm", {5}}, {std::string(60000, 'k'), 1}}).size() < 100);
  // nlohmann's "[json.exception.type_error.302] type must be number, but is string".
  CHECK(error_of({{"cmd", "stream"}, {"z_mm", {5}}, {"time_s", "soon"}}) == "time_s is a number (s)");
  // 2^64 - 1 was "value -1".
  CHECK_THAT(
      error_of(json::parse(R"({"cmd":"program","type":"peristalsis","frequency_hz":18446744073709551615,
                                      "amplitude_mm":5})")),
      Catch::Contains("key 'program.frequency_hz': value 1.84467e+19 is out of range"));
  rispad.signal(SIGTERM);
  CHECK(rispad.wait_for(5000ms) == 0);
}
