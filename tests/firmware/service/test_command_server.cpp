#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <fstream>
#include <future>
#include <mutex>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "adversary_clients.hpp"
#include "rispa/service/command_client.hpp"
#include "rispa/service/command_server.hpp"
#include "test_helpers.hpp"

using nlohmann::json;
using rispa::service::CommandClient;
using rispa::service::CommandServer;
using rispa::service::CommandServerOptions;
using namespace std::chrono_literals;

namespace {

class EchoHandler : public rispa::service::CommandHandler {
 public:
  rispa::service::CommandResult handle(const std::string& cmd, const json& request) override {
    ++calls;
    if (cmd == "arm") throw std::runtime_error("cannot arm: e-stop pressed");
    if (cmd == "stop") return {{"ok", false}, {"error", "nothing to stop"}};
    return {{"cmd", cmd}, {"echo", request}};
  }
  std::atomic<int> calls{0};
};

CommandServerOptions options_for(const std::string& path) {
  CommandServerOptions options;
  options.socket_path = path;
  return options;
}

// Binds a socket at `path` and closes it without unlinking: what a crashed daemon leaves behind.
void leave_stale_socket(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::strncpy(address.sun_path, path.c_str(), sizeof(address.sun_path) - 1);
  REQUIRE(::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) == 0);
  ::close(fd);
}

}  // namespace

TEST_CASE("command server answers line-delimited JSON and adds ok") {
  rispa::testing::ScratchDir dir;
  EchoHandler handler;
  CommandServer server(options_for(dir.file("rispad.sock")), handler);
  CommandClient client(server.path());
  const json reply = client.request({{"cmd", "status"}, {"verbose", true}});
  CHECK(reply["ok"] == true);
  CHECK(reply["cmd"] == "status");
  CHECK(reply["echo"]["verbose"] == true);
  const json refused = client.request({{"cmd", "stop"}});  // the handler's own "ok" is kept
  CHECK(refused["ok"] == false);
  CHECK(refused["error"] == "nothing to stop");

  struct stat st {};
  REQUIRE(::stat(server.path().c_str(), &st) == 0);
  CHECK((st.st_mode & 0777) == 0660);
  server.stop();
  CHECK_FALSE(std::filesystem::exists(dir.file("rispad.sock")));
}

TEST_CASE("malformed requests get error replies and the connection survives") {
  rispa::testing::ScratchDir dir;
  EchoHandler handler;
  CommandServer server(options_for(dir.file("rispad.sock")), handler);
  CommandClient client(server.path());
  const auto error_of = [&](const std::string& line) {
    const json reply = json::parse(client.request_line(line));
    CHECK(reply["ok"] == false);
    return reply["error"].get<std::string>();
  };
  CHECK(error_of("status please") == "request is not valid JSON");
  CHECK(error_of("[1,2,3]") == "request must be a JSON object");
  CHECK(error_of("{}") == "request needs a string \"cmd\"");
  CHECK(error_of(R"({"cmd": 5})") == "request needs a string \"cmd\"");
  CHECK(error_of(R"({"cmd": "fly"})") == "unknown command 'fly'");
  CHECK(error_of(R"({"cmd": "arm"})") == "cannot arm: e-stop pressed");  // handler exception
  CHECK(handler.calls == 1);
  CHECK(client.request({{"cmd", "stats"}})["ok"] == true);  // still connected
  // Two requests in one write, answered in order.
  CHECK(
      client.request_line(std::string(R"({"cmd":"status"})") + '\n' + R"({"cmd":"reset"})").find("status") !=
      std::string::npos);
  CHECK(client.read_reply_line().find("reset") != std::string::npos);
  CHECK(client.request_line(R"({"cmd":"disarm"})").find("disarm") != std::string::npos);
}

TEST_CASE("an oversized request is refused and that connection closed, others unaffected") {
  rispa::testing::ScratchDir dir;
  EchoHandler handler;
  auto options = options_for(dir.file("rispad.sock"));
  options.max_request_bytes = 1024;
  CommandServer server(options, handler);
  CommandClient bystander(server.path());
  CommandClient client(server.path());
  const std::string huge = R"({"cmd":"stream","z":")" + std::string(5000, 'x') + "\"}";
  const json reply = json::parse(client.request_line(huge));
  CHECK(reply["ok"] == false);
  CHECK(reply["error"].get<std::string>().rfind("request too long", 0) == 0);
  CHECK_THROWS(client.request_line(R"({"cmd":"status"})"));  // closed: EPIPE or end of stream
  CHECK(bystander.request({{"cmd", "status"}})["ok"] == true);
  CHECK(handler.calls == 1);
}

TEST_CASE("several clients are served concurrently") {
  rispa::testing::ScratchDir dir;
  EchoHandler handler;
  CommandServer server(options_for(dir.file("rispad.sock")), handler);
  std::atomic<int> good{0};
  std::vector<std::thread> clients;
  for (int c = 0; c < 4; ++c) {
    clients.emplace_back([&, c] {
      CommandClient client(server.path());
      for (int i = 0; i < 50; ++i) {
        const json reply = client.request({{"cmd", "status"}, {"client", c}, {"i", i}});
        if (reply["ok"] == true && reply["echo"]["client"] == c && reply["echo"]["i"] == i) ++good;
      }
    });
  }
  for (auto& t : clients) t.join();
  CHECK(good == 200);
  CHECK(server.requests_served() == 200);

  auto limited = options_for(dir.file("limited.sock"));
  limited.max_clients = 1;
  limited.reserve_clients = 0;
  CommandServer small(limited, handler);
  CommandClient first(small.path());
  CHECK(first.request({{"cmd", "status"}})["ok"] == true);
  CommandClient second(small.path());
  CHECK(json::parse(second.request_line(R"({"cmd":"status"})"))["error"] == "too many clients");
}

TEST_CASE("socket path: stale file replaced, live socket and other files refused") {
  rispa::testing::ScratchDir dir;
  EchoHandler handler;
  const std::string path = dir.file("rispad.sock");
  leave_stale_socket(path);
  {
    CommandServer server(options_for(path), handler);
    CHECK(CommandClient(path).request({{"cmd", "status"}})["ok"] == true);
    // A second daemon must not steal the socket of a running one.
    CHECK_THROWS_WITH(CommandServer(options_for(path), handler), Catch::Contains("in use"));
    CHECK(CommandClient(path).request({{"cmd", "status"}})["ok"] == true);
  }
  const std::string regular = dir.file("notes.txt");
  std::ofstream(regular) << "keep me";
  CHECK_THROWS_WITH(CommandServer(options_for(regular), handler), Catch::Contains("not a socket"));
  CHECK(rispa::testing::read_file(regular) == "keep me");
  CHECK_THROWS_WITH(CommandServer(options_for(dir.file("missing/rispad.sock")), handler),
                    Catch::Contains("does not exist"));
  CHECK_THROWS_AS(CommandClient(dir.file("nobody.sock")), std::system_error);
}

namespace {

// "program" takes until release() (a long build); "stop" answers at once; "leak" throws what a
// careless json access throws.
class SlowHandler : public rispa::service::CommandHandler {
 public:
  rispa::service::CommandResult handle(const std::string& cmd, const json& request) override {
    if (cmd == "leak") return json{{"x", request.at("missing").get<int>()}};
    if (cmd != "program") return json{{"cmd", cmd}};
    return rispa::service::CommandResult::later([this] {
      std::unique_lock lock(mutex_);
      ++started_;
      changed_.notify_all();
      changed_.wait(lock, [this] { return released_; });
      return json{{"cmd", "program"}, {"built", true}};
    });
  }
  void wait_started(int count) {
    std::unique_lock lock(mutex_);
    REQUIRE(changed_.wait_for(lock, 5s, [&] { return started_ >= count; }));
  }
  void release() {
    const std::lock_guard lock(mutex_);
    released_ = true;
    changed_.notify_all();
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  int started_ = 0;
  bool released_ = false;
};

template <typename F>
std::chrono::milliseconds time_of(F&& f) {
  const auto start = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - start);
}

}  // namespace

TEST_CASE("a slow command is answered later; the other clients are served meanwhile") {
  rispa::testing::ScratchDir dir;
  SlowHandler handler;
  CommandServer server(options_for(dir.file("rispad.sock")), handler);
  CommandClient builder(server.path(), 10s);
  auto program = std::async(std::launch::async, [&] { return builder.request({{"cmd", "program"}}); });
  handler.wait_started(1);
  CommandClient operator_client(server.path(), 1s);
  CHECK(time_of([&] { CHECK(operator_client.request({{"cmd", "stop"}})["cmd"] == "stop"); }) < 500ms);
  CHECK(operator_client.request({{"cmd", "status"}})["ok"] == true);
  CHECK(program.wait_for(0s) == std::future_status::timeout);  // still being built
  handler.release();
  const json built = program.get();
  CHECK(built["built"] == true);
  CHECK(built["ok"] == true);
  // On its own connection the replies keep the order of the requests.
  CHECK(builder.request_line(std::string(R"({"cmd":"program"})") + '\n' + R"({"cmd":"status"})")
            .find("built") != std::string::npos);
  CHECK(builder.read_reply_line().find("status") != std::string::npos);
}

TEST_CASE("an unknown command's name is quoted bounded") {
  rispa::testing::ScratchDir dir;
  EchoHandler handler;
  CommandServer server(options_for(dir.file("rispad.sock")), handler);
  CommandClient client(server.path());
  const json unknown = client.request({{"cmd", std::string(60000, 'n')}});
  CHECK(unknown["ok"] == false);
  CHECK(unknown["error"].get<std::string>().size() < 64);
  CHECK_THAT(unknown["error"].get<std::string>(), Catch::StartsWith("unknown command 'nnnn"));
}

TEST_CASE("a handler's library exception is answered without the library's text") {
  rispa::testing::ScratchDir dir;
  SlowHandler handler;
  auto options = options_for(dir.file("rispad.sock"));
  options.commands.push_back("leak");
  CommandServer server(options, handler);
  CommandClient client(server.path());
  // at() on a missing key throws nlohmann's "[json.exception.out_of_range.403] key 'missing' not found".
  const json reply = client.request({{"cmd", "leak"}});
  CHECK(reply["ok"] == false);
  CHECK(reply["error"] == "a value in the request has the wrong type");
}

TEST_CASE("idle clients are closed after the idle timeout; a half-closed client still gets its reply") {
  rispa::testing::ScratchDir dir;
  EchoHandler handler;
  auto options = options_for(dir.file("rispad.sock"));
  options.idle_timeout = 300ms;
  CommandServer server(options, handler);
  rispa::testing::RawConnection idle(server.path());
  CHECK(idle.closed_by_server_within(3s));
  rispa::testing::RawConnection half(server.path());
  REQUIRE(half.send_line(R"({"cmd":"status"})"));
  ::shutdown(half.fd(), SHUT_WR);
  char reply[4096] = {};
  std::size_t got = 0;
  pollfd pfd{half.fd(), POLLIN, 0};
  while (got < sizeof(reply) - 1 && ::poll(&pfd, 1, 2000) > 0) {
    const ssize_t n = ::recv(half.fd(), reply + got, sizeof(reply) - 1 - got, 0);
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  CHECK(json::parse(std::string(reply, got))["cmd"] == "status");
}

TEST_CASE("a client that sends without reading is no longer read beyond the output cap, then closed") {
  rispa::testing::ScratchDir dir;
  EchoHandler handler;
  auto options = options_for(dir.file("rispad.sock"));
  options.max_output_bytes = 16 * 1024;
  options.idle_timeout = 1s;
  CommandServer server(options, handler);
  rispa::testing::RawConnection flooder(server.path());
  const std::size_t sent = flooder.flood(std::size_t{1} << 20);
  const std::size_t requests = sent / std::string(R"({"cmd":"status"})"
                                                  "\n")
                                          .size();
  INFO("sent " << sent << " bytes, served " << server.requests_served());
  // Only what fits the socket buffers and the cap was answered, not the whole megabyte (61 680
  // requests): before the cap every request was answered into an unbounded buffer.
  CHECK(sent < (std::size_t{1} << 20));
  CHECK(server.requests_served() < requests);
  CHECK(server.requests_served() < 20000);
  CommandClient bystander(server.path(), 1s);
  CHECK(bystander.request({{"cmd", "status"}})["ok"] == true);
  CHECK(flooder.closed_by_server_within(5s));
}

TEST_CASE("with every slot taken, a reserve slot still takes the operator's stop") {
  rispa::testing::ScratchDir dir;
  EchoHandler handler;
  auto options = options_for(dir.file("rispad.sock"));
  options.max_clients = 3;
  options.reserve_clients = 1;
  CommandServer server(options, handler);
  std::vector<std::unique_ptr<rispa::testing::RawConnection>> idle;
  for (int i = 0; i < 3; ++i) idle.push_back(std::make_unique<rispa::testing::RawConnection>(server.path()));
  {
    CommandClient stop(server.path(), 1s);
    const json reply = stop.request({{"cmd", "stop"}});
    CHECK(reply["ok"] == false);  // EchoHandler's "nothing to stop": the handler answered
    CHECK(reply["error"] == "nothing to stop");
    CHECK_THROWS(stop.request({{"cmd", "status"}}));  // one reply, then closed
  }
  {
    CommandClient other(server.path(), 1s);
    CHECK_THAT(other.request({{"cmd", "program"}})["error"].get<std::string>(),
               Catch::StartsWith("too many clients: this connection may only send status, stop, disarm"));
  }
  // The reserve slot held by a silent connection frees itself after reserve_timeout.
  rispa::testing::RawConnection squatter(server.path());
  std::this_thread::sleep_for(100ms);
  CHECK(json::parse(CommandClient(server.path(), 1s).request_line(R"({"cmd":"status"})"))["error"] ==
        "too many clients");
  CHECK(squatter.closed_by_server_within(4s));
  CHECK(CommandClient(server.path(), 1s).request({{"cmd", "status"}})["ok"] == true);
}
