// The stroke rule through rispactl, as the operator types it (the socket's JSON is tested in
// test_stroke_rule.cpp): a regulation target, a streamed set-point and a protocol phase beyond the 20 mm
// stroke of config/sim.toml are refused with the key (and for a protocol file, line and key), and nothing
// moves.

#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>

#include "process.hpp"
#include "rispactl_run.hpp"
#include "rispad_instance.hpp"

using rispa::testing::Ctl;
using rispa::testing::rispactl;

TEST_CASE("stroke rule: rispactl's program, stream and protocol refuse a reference beyond the stroke",
          "[daemon][stroke][e2e]") {
  rispa::testing::ScratchDir scratch;
  const std::string protocol =
      scratch.write("beyond.toml",
                    "[[phase]]\nname = \"deep\"\ntype = \"regulation\"\ntarget_mm = 20.5\ntime_s = 3\n"
                    "duration_s = 5\n");
  rispa::testing::RispadInstance rispad(scratch, "stroke");
  REQUIRE(rispad.wait_state("running")["state"] == "running");
  const std::string out = scratch.file("ctl");
  const struct {
    std::string args, expected;
  } cases[] = {
      {"program regulation target_mm=20.5 time_s=3",
       "program.target_mm: 20.5 mm is beyond the stroke (0..20 mm)"},
      {"program regulation target_mm=100 time_s=3",
       "program.target_mm: 100 mm is beyond the stroke (0..20 mm)"},
      {"program peristalsis frequency_hz=0.5 amplitude_mm=15 offset_mm=6",
       "offset_mm + amplitude_mm = 21 mm is beyond the stroke (0..20 mm)"},
      {"program peristalsis frequency_hz=0.5 occlusion_pct=80",
       "80 % of a0 = 26 mm: 20.8 mm is beyond the stroke"},
      {"stream z_mm=21", "z_mm: 21 mm is beyond the stroke (0..20 mm)"},
      {"protocol check " + protocol,
       "beyond.toml:4: key 'phase[1].target_mm': 20.5 mm is beyond the stroke (0..20 mm)"},
      {"protocol start " + protocol, "key 'phase[1].target_mm': 20.5 mm is beyond the stroke"},
  };
  for (const auto& c : cases) {
    const Ctl result = rispactl(rispad.socket(), c.args, out);
    INFO(c.args << " -> exit " << result.code << ": " << result.out);
    CHECK(result.code == 1);
    CHECK(result.out.find(c.expected) != std::string::npos);
  }
  // Nothing was switched in: the configuration's wave still runs; the stroke itself is accepted.
  const auto status = rispad.request({{"cmd", "status"}});
  CHECK(status["program"]["type"] == "peristalsis");
  CHECK(rispactl(rispad.socket(), "program regulation target_mm=20 time_s=3", out).code == 0);
  rispad.process().signal(SIGTERM);
  CHECK(rispad.process().wait_for(std::chrono::milliseconds(10000)) == 0);
}
