#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "rispa/service/command_client.hpp"
#include "rispa/service/command_server.hpp"
#include "test_helpers.hpp"

using nlohmann::json;
using rispa::service::CommandClient;
using rispa::service::CommandServer;
using rispa::service::CommandServerOptions;

namespace {

class EchoHandler : public rispa::service::CommandHandler {
 public:
  json handle(const std::string& cmd, const json& request) override {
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
  rispa::testing::TempDir dir;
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
  rispa::testing::TempDir dir;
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
  CHECK(client.request_line(R"({"cmd":"status"})" "\n" R"({"cmd":"reset"})").find("status") != std::string::npos);
  CHECK(client.read_reply_line().find("reset") != std::string::npos);
  CHECK(client.request_line(R"({"cmd":"disarm"})").find("disarm") != std::string::npos);
}

TEST_CASE("an oversized request is refused and that connection closed, others unaffected") {
  rispa::testing::TempDir dir;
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
  rispa::testing::TempDir dir;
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
  CommandServer small(limited, handler);
  CommandClient first(small.path());
  CHECK(first.request({{"cmd", "status"}})["ok"] == true);
  CommandClient second(small.path());
  CHECK(json::parse(second.request_line(R"({"cmd":"status"})"))["error"] == "too many clients");
}

TEST_CASE("socket path: stale file replaced, live socket and other files refused") {
  rispa::testing::TempDir dir;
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
