#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <string>

#include "requests.hpp"
#include "rispa/service/command_server.hpp"
#include "test_helpers.hpp"

using nlohmann::json;
using rispa::ctl::UsageError;

TEST_CASE("rispactl builds program and stream requests from key=value arguments") {
  CHECK(rispa::ctl::program_request({"peristalsis", "frequency_hz=0.05", "amplitude_mm=15"}) ==
        json{{"cmd", "program"}, {"type", "peristalsis"}, {"frequency_hz", 0.05}, {"amplitude_mm", 15}});
  CHECK(
      rispa::ctl::program_request({"regulation", "targets_mm=15,15,15,15,15", "time_s=3"}) ==
      json{{"cmd", "program"}, {"type", "regulation"}, {"targets_mm", {15, 15, 15, 15, 15}}, {"time_s", 3}});
  CHECK(rispa::ctl::program_request({"preset", "name=dyspepsia"}) ==
        json{{"cmd", "program"}, {"type", "preset"}, {"name", "dyspepsia"}});
  CHECK(rispa::ctl::program_request({"trajectory", "path=/x.csv", "loop=true"})["loop"] == true);
  CHECK(rispa::ctl::program_request({R"({"type":"preset","name":"dumping"})"}) ==
        json{{"cmd", "program"}, {"type", "preset"}, {"name", "dumping"}});
  CHECK(rispa::ctl::stream_request({"z_mm=1,2.5,3,4,5"}) ==
        json{{"cmd", "stream"}, {"z_mm", {1, 2.5, 3, 4, 5}}});
  CHECK(rispa::ctl::stream_request_from_line("  z_mm=1,2,3,4,5 hold_s=0.5") ==
        json{{"cmd", "stream"}, {"z_mm", {1, 2, 3, 4, 5}}, {"hold_s", 0.5}});
  CHECK(rispa::ctl::stream_request_from_line(R"({"z_mm":[1,2,3,4,5]})")["z_mm"].size() == 5);
  CHECK(rispa::ctl::parse_value("nan") == "nan");  // not a finite number: stays a string
  CHECK(rispa::ctl::parse_value("-7") == -7);

  CHECK_THROWS_AS(rispa::ctl::program_request({}), UsageError);
  CHECK_THROWS_AS(rispa::ctl::program_request({"peristalsis", "frequency_hz"}), UsageError);
  CHECK_THROWS_AS(rispa::ctl::program_request({"frequency_hz=1"}), UsageError);  // no type
  CHECK_THROWS_AS(rispa::ctl::program_request({"{not json"}), UsageError);
  CHECK_THROWS_AS(rispa::ctl::stream_request({"cmd=arm"}), UsageError);
  CHECK_THROWS_AS(rispa::ctl::stream_request({"z_mm=1,,2"}), UsageError);
  CHECK_THROWS_AS(rispa::ctl::stream_request({}), UsageError);
}

TEST_CASE("rispactl builds inject requests: a fault name, then key=value") {
  CHECK(rispa::ctl::inject_request({"sensor_stuck", "hcs=2"}) ==
        json{{"cmd", "inject"}, {"fault", "sensor_stuck"}, {"hcs", 2}});
  CHECK(rispa::ctl::inject_request({"list"}) == json{{"cmd", "inject"}, {"fault", "list"}});
  CHECK(rispa::ctl::inject_request({"sensor_stuck", "hcs=1", "at_s=20.5"}) ==
        json{{"cmd", "inject"}, {"fault", "sensor_stuck"}, {"hcs", 1}, {"at_s", 20.5}});
  CHECK_THROWS_AS(rispa::ctl::inject_request({}), UsageError);
  CHECK_THROWS_AS(rispa::ctl::inject_request({"hcs=2"}), UsageError);
}

namespace {

class ScriptedHandler : public rispa::service::CommandHandler {
 public:
  rispa::service::CommandResult handle(const std::string& cmd, const json& request) override {
    if (cmd == "arm") throw std::runtime_error("trip latched: reset first");
    return {{"cmd", cmd}, {"request", request}};
  }
};

int run(const std::string& command_line) {
  const int status = std::system(command_line.c_str());
  REQUIRE(WIFEXITED(status));
  return WEXITSTATUS(status);
}

}  // namespace

TEST_CASE("rispactl exits 0 on ok, 1 on an error reply, 2 on usage or connection errors") {
  rispa::testing::ScratchDir dir;
  ScriptedHandler handler;
  rispa::service::CommandServerOptions options;
  options.socket_path = dir.file("rispad.sock");
  rispa::service::CommandServer server(options, handler);
  const std::string ctl = std::string(RISPACTL_PATH) + " --socket " + options.socket_path + " ";
  const std::string out = dir.file("out.txt");

  CHECK(run(ctl + "status > " + out) == 0);
  CHECK(json::parse(rispa::testing::read_file(out))["cmd"] == "status");
  CHECK(rispa::testing::read_file(out).find("\n  \"ok\": true") != std::string::npos);  // pretty-printed
  CHECK(run(ctl + "program peristalsis frequency_hz=0.05 amplitude_mm=15 > " + out) == 0);
  CHECK(json::parse(rispa::testing::read_file(out))["request"]["amplitude_mm"] == 15);
  CHECK(run(ctl + "arm > " + out) == 1);
  CHECK(json::parse(rispa::testing::read_file(out))["error"] == "trip latched: reset first");
  CHECK(run("printf 'z_mm=1,2,3,4,5\\n\\n{\"z_mm\":[5,4,3,2,1]}\\n' | " + ctl + "stream > " + out) == 0);
  const std::string streamed = rispa::testing::read_file(out);
  CHECK(streamed.find("\"z_mm\": [\n") != std::string::npos);
  CHECK(std::count(streamed.begin(), streamed.end(), '{') >= 4);  // two replies, each with a nested request

  CHECK(run(ctl + "program peristalsis frequency_hz 2> " + out) == 2);
  CHECK(rispa::testing::read_file(out).find("expected key=value") != std::string::npos);
  CHECK(run(ctl + "fly 2> /dev/null") == 2);
  CHECK(run(std::string(RISPACTL_PATH) + " --socket " + dir.file("none.sock") + " status 2> " + out) == 2);
  CHECK(rispa::testing::read_file(out).find("No such file or directory") != std::string::npos);
  CHECK(run(std::string(RISPACTL_PATH) + " --help > /dev/null") == 0);
}
