// One stroke rule for every program type at every entry point (issue 12 item 6): a reference beyond the
// model's stroke is refused by --check-config, --program and the command socket's `program` and `stream`,
// with a message naming the key and the bound. The rig here has a 10 mm stroke, so the shipped presets'
// 15 mm contraction is beyond it too.

#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "process.hpp"
#include "rispa/service/command_client.hpp"

using namespace std::chrono_literals;
using nlohmann::json;

namespace {

const std::string kBase = std::string(RISPA_SOURCE_DIR) + "/tests/firmware/daemon/configs/valid_base.toml";

using rispa::testing::replace_once;

// valid_base.toml with a 10 mm stroke (and the guard around it), running an 8 mm wave; `program` replaces
// the wave's keys when given. Written to `name` in the scratch directory.
std::string short_stroke_config(const rispa::testing::ScratchDir& scratch, const std::string& name,
                                const std::string& program = "") {
  std::string text = rispa::testing::read_file(kBase);
  replace_once(text, "ring_count = 1", "ring_count = 1\nstroke_m = 0.010");
  replace_once(text, "stroke_min_mm = -3.0", "stroke_min_mm = -2.0");
  replace_once(text, "stroke_max_mm = 23.0", "stroke_max_mm = 12.0");
  replace_once(text, "amplitude_mm = 15.0", "amplitude_mm = 8.0");
  if (!program.empty())
    replace_once(text, "type = \"peristalsis\"\nfrequency_hz = 0.05\namplitude_mm = 8.0", program);
  const std::string path = scratch.write(name, text);
  return path;
}

struct Beyond {
  std::string program;   // JSON of a program (the socket adds "cmd")
  std::string expected;  // in the error
};

// Every program type with a parameter that puts its reference beyond the 10 mm stroke.
std::vector<Beyond> beyond_stroke(const std::string& trajectory_csv) {
  return {
      {R"({"type":"regulation","target_mm":[15],"time_s":3})",
       "program.target_mm: 15 mm is beyond the stroke (0..10 mm)"},
      {R"({"type":"regulation","target_mm":[5,5,12,5,5],"time_s":3})",
       "program.target_mm: HCS 3: 12 mm is beyond the stroke (0..10 mm)"},
      {R"({"type":"regulation","target_mm":[-1],"time_s":3})", "out of range"},
      {R"({"type":"peristalsis","frequency_hz":0.05,"amplitude_mm":15})",
       "program.amplitude_mm: 15 mm is beyond the stroke (0..10 mm)"},
      {R"({"type":"peristalsis","frequency_hz":0.05,"amplitude_mm":8,"offset_mm":5,"ramp_s":2})",
       "program.amplitude_mm: offset_mm + amplitude_mm = 13 mm is beyond the stroke (0..10 mm)"},
      {R"({"type":"peristalsis","frequency_hz":0.05,"amplitude_mm":0,"offset_mm":11})",
       "program.offset_mm: 11 mm is beyond the stroke (0..10 mm)"},
      {R"({"type":"preset","name":"dumping"})",
       "program.name: preset 'dumping': 15 mm is beyond the stroke (0..10 mm)"},
      {R"({"type":"trajectory","file":")" + trajectory_csv + R"("})", "z1: outside the stroke [0, 10] mm"},
  };
}

std::string write_trajectory(const rispa::testing::ScratchDir& scratch) {
  const std::string path = scratch.write("beyond.csv", "t,z1,z2,z3,z4,z5\n0,0,0,0,0,0\n2,12,5,5,5,5\n");
  return path;
}

std::unique_ptr<rispa::service::CommandClient> connect(const std::string& socket) {
  for (int i = 0; i < 500; ++i) {
    try {
      return std::make_unique<rispa::service::CommandClient>(socket);
    } catch (const std::system_error&) {
      std::this_thread::sleep_for(10ms);
    }
  }
  FAIL("no connection to " << socket);
  return nullptr;
}

}  // namespace

TEST_CASE("stroke rule: --program refuses every program type beyond the stroke (exit 2, key and bound)",
          "[daemon][stroke][e2e]") {
  rispa::testing::ScratchDir scratch;
  const std::string config = short_stroke_config(scratch, "short_stroke.toml");
  for (const Beyond& beyond : beyond_stroke(write_trajectory(scratch))) {
    std::string err;
    const int code = rispa::testing::run(
        {RISPAD_PATH, "--config", config, "--virtual-time", "--duration", "2", "--program", beyond.program},
        scratch.file("program"), nullptr, &err);
    INFO(beyond.program << " -> exit " << code << ": " << err);
    CHECK(code == 2);
    CHECK(err.find(beyond.expected) != std::string::npos);
  }
  // Within the stroke the same types run.
  for (const char* ok : {R"({"type":"regulation","target_mm":[10],"time_s":1})",
                         R"({"type":"peristalsis","frequency_hz":0.5,"amplitude_mm":6,"offset_mm":4})"}) {
    std::string err;
    const int code = rispa::testing::run({RISPAD_PATH, "--config", config, "--virtual-time", "--duration",
                                          "1", "--socket", scratch.file("ok.sock"), "--program", ok},
                                         scratch.file("ok"), nullptr, &err);
    INFO(ok << " -> " << err);
    CHECK(code == 0);
  }
}

TEST_CASE("stroke rule: --check-config refuses every program type beyond the stroke in [program]",
          "[daemon][stroke][config][e2e]") {
  rispa::testing::ScratchDir scratch;
  const std::string csv = write_trajectory(scratch);
  struct Case {
    std::string program;  // [program] keys
    std::string expected;
  };
  const Case cases[] = {
      {"type = \"regulation\"\ntarget_mm = [15.0]\ntime_s = 3.0",
       "key 'program.target_mm': 15 mm is beyond the stroke (0..10 mm)"},
      {"type = \"peristalsis\"\nfrequency_hz = 0.05\namplitude_mm = 8.0\noffset_mm = 5.0",
       "key 'program.amplitude_mm': offset_mm + amplitude_mm = 13 mm is beyond the stroke (0..10 mm)"},
      {"type = \"preset\"\nname = \"normal\"",
       "key 'program.name': preset 'normal': 15 mm is beyond the stroke (0..10 mm)"},
      {"type = \"trajectory\"\nfile = \"" + csv + "\"", "z1: outside the stroke [0, 10] mm"},
  };
  int number = 0;
  for (const Case& c : cases) {
    const std::string config =
        short_stroke_config(scratch, "case" + std::to_string(++number) + ".toml", c.program);
    std::string err;
    const int code =
        rispa::testing::run({RISPAD_PATH, "--check-config", config}, scratch.file("check"), nullptr, &err);
    INFO(c.program << " -> exit " << code << ": " << err);
    CHECK(code == 2);
    CHECK(err.find(c.expected) != std::string::npos);
  }
  // A preset within the stroke (gastroparesis contracts by 6 mm) passes.
  const std::string within =
      short_stroke_config(scratch, "within.toml", "type = \"preset\"\nname = \"gastroparesis\"");
  std::string err;
  const int code =
      rispa::testing::run({RISPAD_PATH, "--check-config", within}, scratch.file("within"), nullptr, &err);
  INFO(err);
  CHECK(code == 0);
}

TEST_CASE("stroke rule: the socket's program and stream refuse a reference beyond the stroke while running",
          "[daemon][stroke][socket][e2e]") {
  rispa::testing::ScratchDir scratch;
  const std::string socket = scratch.file("rispad.sock");
  const std::string csv = write_trajectory(scratch);
  rispa::testing::Process rispad(
      {RISPAD_PATH, "--config", short_stroke_config(scratch, "short_stroke.toml"), "--socket", socket},
      scratch.file("rispad"));
  const auto client = connect(socket);
  for (int i = 0; i < 300 && client->request({{"cmd", "status"}}).value("state", "") != "running"; ++i) {
    std::this_thread::sleep_for(10ms);
  }
  REQUIRE(client->request({{"cmd", "status"}})["state"] == "running");

  for (const Beyond& beyond : beyond_stroke(csv)) {
    json request = json::parse(beyond.program);
    request["cmd"] = "program";
    const json reply = client->request(request);
    INFO(request.dump() << " -> " << reply.dump());
    CHECK(reply["ok"] == false);
    CHECK(reply.value("error", "").find(beyond.expected) != std::string::npos);
  }
  const json stream = client->request({{"cmd", "stream"}, {"z_mm", {5, 5, 5, 10.5, 5}}});
  INFO(stream.dump());
  CHECK(stream["ok"] == false);
  CHECK(stream.value("error", "") == "z_mm: HCS 4: 10.5 mm is beyond the stroke (0..10 mm)");
  const json broadcast = client->request({{"cmd", "stream"}, {"z_mm", {-0.5}}});
  INFO(broadcast.dump());
  CHECK(broadcast.value("error", "") == "z_mm: -0.5 mm is below the stroke (0..10 mm)");

  // Nothing was switched in: the wave still runs; a program within the stroke still loads.
  const json status = client->request({{"cmd", "status"}});
  CHECK(status["state"] == "running");
  CHECK(status["program"]["type"] == "peristalsis");
  CHECK(client->request(
            {{"cmd", "program"}, {"type", "regulation"}, {"target_mm", {10}}, {"time_s", 1}})["ok"] == true);
  CHECK(client->request({{"cmd", "stream"}, {"z_mm", {10}}})["ok"] == true);
  rispad.signal(SIGTERM);
  CHECK(rispad.wait_for(5000ms) == 0);
}
