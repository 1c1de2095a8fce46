// Protocol files (protocol.hpp): the example loads; every broken file is refused with its file, line
// and key before anything runs; markers are sanitised for the CSV; the mailbox hands a scheduled
// program over at its period, not before.

#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <fstream>

#include "process.hpp"
#include "rispa/config/section_reader.hpp"
#include "rispa/daemon/configuration.hpp"
#include "rispa/daemon/mailbox.hpp"
#include "rispa/daemon/marker_book.hpp"
#include "rispa/daemon/protocol.hpp"

using rispa::daemon::ProgramKind;

namespace {

const rispa::daemon::Configuration& sim() {
  static const auto configuration =
      rispa::daemon::load_configuration(std::string(RISPA_SOURCE_DIR) + "/config/sim.toml");
  return configuration;
}

struct Refusal {
  std::string file;
  int64_t line = 0;
  std::string key;
  std::string what;
};

// Writes `text` to a file and loads it: the ConfigError it raises (an empty key when it loads).
Refusal refusal_of(const rispa::testing::ScratchDir& scratch, const std::string& text) {
  const std::string path = scratch.write("protocol.toml", text);
  try {
    (void)rispa::daemon::load_protocol(path, sim());
  } catch (const rispa::config::ConfigError& error) {
    return {error.file(), error.line(), error.key(), error.what()};
  }
  return {};
}

const char* const kGoodPhase =
    "[[phase]]\nname = \"healthy\"\ntype = \"peristalsis\"\nfrequency_hz = 0.05\n"
    "amplitude_mm = 15.0\nduration_s = 60\n\n";

}  // namespace

TEST_CASE("protocol files: the example loads with its phases", "[daemon][protocol]") {
  const auto protocol = rispa::daemon::load_protocol(
      std::string(RISPA_SOURCE_DIR) + "/config/protocols/healthy_then_pathological.toml", sim());
  REQUIRE(protocol.phases.size() == 4);
  CHECK(protocol.phases[0].spec.kind == ProgramKind::peristalsis);
  CHECK(protocol.phases[0].spec.frequency_hz == 0.05);
  CHECK(protocol.phases[1].spec.kind == ProgramKind::preset);
  CHECK(protocol.phases[1].spec.preset == "gastroparesis");
  CHECK(protocol.phases[1].name == "pathological");
  CHECK(protocol.phases[2].spec.kind == ProgramKind::regulation);
  CHECK(protocol.phases[3].spec.kind == ProgramKind::rest);
  CHECK(protocol.total_s() == 160.0);
}

TEST_CASE("protocol files: until = \"end\", repeat and from_rest", "[daemon][protocol]") {
  rispa::testing::ScratchDir scratch;
  const std::string path = scratch.file("p.toml");
  std::ofstream(path)
      << kGoodPhase
      << "[[phase]]\nname = \"squeeze\"\ntype = \"regulation\"\ntarget_mm = [10]\ntime_s = 4\n"
         "until = \"end\"\nrepeat = 3\nfrom_rest = true\n\n[[phase]]\nname = \"still\"\ntype = \"hold\"\n"
         "duration_s = 5\n";
  const auto protocol = rispa::daemon::load_protocol(path, sim());
  REQUIRE(protocol.phases.size() == 3);
  CHECK(protocol.phases[1].until_end);
  CHECK(protocol.phases[1].duration_s == 4.0);  // the regulation's own time
  CHECK(protocol.phases[1].repeat == 3);
  CHECK(protocol.phases[1].from_rest);
  CHECK(protocol.phases[2].spec.kind == ProgramKind::hold);
  CHECK(protocol.total_s() == 60.0 + 12.0 + 5.0);
}

TEST_CASE("protocol files: each broken file names its file, line and key", "[daemon][protocol]") {
  rispa::testing::ScratchDir scratch;
  const std::string file = scratch.file("protocol.toml");
  struct Case {
    const char* what;
    std::string text;
    int64_t line;
    const char* key;
    const char* says;
  };
  const std::vector<Case> cases = {
      {"unknown phase type",
       std::string(kGoodPhase) + "[[phase]]\nname = \"x\"\ntype = \"dance\"\nduration_s = 5\n", 10,
       "phase[2].type", "unknown phase type"},
      {"missing duration", std::string(kGoodPhase) + "[[phase]]\nname = \"x\"\ntype = \"rest\"\n", 8,
       "phase[2].duration_s", "required key is missing"},
      {"negative duration",
       std::string(kGoodPhase) + "[[phase]]\nname = \"x\"\ntype = \"rest\"\nduration_s = -3\n", 11,
       "phase[2].duration_s", "must be positive"},
      {"zero duration", "[[phase]]\nname = \"x\"\ntype = \"hold\"\nduration_s = 0\n", 4,
       "phase[1].duration_s", "must be positive"},
      {"infinite duration", "[[phase]]\nname = \"x\"\ntype = \"hold\"\nduration_s = inf\n", 4,
       "phase[1].duration_s", "must be finite"},
      {"an unknown key",
       std::string(kGoodPhase) + "[[phase]]\nname = \"x\"\ntype = \"rest\"\nduration_s = 5\ncolour = 3\n", 12,
       "phase[2].colour", "unknown key"},
      {"an unknown top-level key", std::string("speed = 2\n") + kGoodPhase, 1, "speed", "unknown key"},
      {"an unknown preset",
       "[[phase]]\nname = \"x\"\ntype = \"preset\"\npreset = \"hiccup\"\nduration_s = 5\n", 4,
       "phase[1].preset", "normal"},
      {"a program key of another type",
       "[[phase]]\nname = \"x\"\ntype = \"preset\"\npreset = \"normal\"\n"
       "frequency_hz = 1\nduration_s = 5\n",
       5, "phase[1].frequency_hz", "unknown key"},
      {"a regulation beyond the stroke",
       "[[phase]]\nname = \"x\"\ntype = \"regulation\"\ntarget_mm = [40]\n"
       "time_s = 2\nduration_s = 5\n",
       4, "phase[1].target_mm", "beyond the stroke"},
      {"a peristalsis frequency out of range",
       "[[phase]]\nname = \"x\"\ntype = \"peristalsis\"\nfrequency_hz = 50\n"
       "amplitude_mm = 5\nduration_s = 5\n",
       4, "phase[1].frequency_hz", "out of range"},
      {"a trajectory file that does not exist",
       "[[phase]]\nname = \"x\"\ntype = \"trajectory\"\nfile = \"nowhere.csv\"\n"
       "until = \"end\"\n",
       4, "phase[1].file", ""},
      {"until = end of a periodic program",
       std::string(kGoodPhase) + "[[phase]]\nname = \"x\"\ntype = \"peristalsis\"\n"
                                 "frequency_hz = 1\namplitude_mm = 5\nuntil = \"end\"\n",
       13, "phase[2].until", "never ends"},
      {"duration and until",
       "[[phase]]\nname = \"x\"\ntype = \"regulation\"\ntarget_mm = [5]\ntime_s = 2\n"
       "until = \"end\"\nduration_s = 3\n",
       6, "phase[1].until", "not both"},
      {"a phase without a name", "[[phase]]\ntype = \"rest\"\nduration_s = 3\n", 1, "phase[1].name",
       "required key"},
      {"a phase on_end", "[[phase]]\nname = \"x\"\ntype = \"rest\"\nduration_s = 3\non_end = \"idle\"\n", 5,
       "phase[1].on_end", "[program] on_end"},
      {"a repeat of 0", "[[phase]]\nname = \"x\"\ntype = \"rest\"\nduration_s = 3\nrepeat = 0\n", 5,
       "phase[1].repeat", "out of range"},
      {"no phase at all", "# nothing\n", 1, "phase", "at least one"},
  };
  for (const Case& c : cases) {
    INFO(c.what);
    const Refusal refusal = refusal_of(scratch, c.text);
    CHECK(refusal.file == file);
    CHECK(refusal.line == c.line);
    CHECK(refusal.key == c.key);
    CHECK_THAT(refusal.what, Catch::Contains(c.says));
    CHECK_THAT(refusal.what,
               Catch::StartsWith(file + ":" + std::to_string(c.line) + ": key '" + c.key + "'"));
  }
}

TEST_CASE("protocol files: a FIFO or a missing file is refused without reading", "[daemon][protocol]") {
  rispa::testing::ScratchDir scratch;
  const std::string fifo = scratch.file("fifo.toml");
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  CHECK_THROWS_WITH(rispa::daemon::load_protocol(fifo, sim()), Catch::Contains("not a regular file"));
  CHECK_THROWS_WITH(rispa::daemon::load_protocol(scratch.file("none.toml"), sim()),
                    Catch::Contains("no such file"));
}

TEST_CASE("markers: commas, quotes and newlines cannot break the CSV", "[daemon][protocol]") {
  using rispa::daemon::marker_text;
  CHECK(marker_text("meal added, 250 ml") == "meal added  250 ml");
  CHECK(marker_text("  \"a\"\nb\r\tc  ") == "a  b  c");
  CHECK_THROWS_WITH(marker_text(" \n "), Catch::Contains("needs some text"));
  CHECK_THROWS_WITH(marker_text(std::string(121, 'x')), Catch::Contains("at most 120 bytes"));
  rispa::daemon::MarkerBook book;
  CHECK(book.add("one") == 1u);
  CHECK(book.add("two") == 2u);
  CHECK(book.add("three") == 3u);
  CHECK(book.take(0, 2) == "one; two");
  CHECK(book.take(2, 3) == "three");
  CHECK(book.take(3, 3).empty());
}

TEST_CASE("mailbox: a scheduled program is taken at its period, not before", "[daemon][protocol]") {
  rispa::daemon::Mailbox mailbox;
  CHECK_FALSE(mailbox.successor_missing());  // no protocol: nothing to wait for
  mailbox.expect_successors(true);
  CHECK(mailbox.successor_missing());
  auto program = std::make_unique<rispa::daemon::Program>();
  program->start_period = 100;
  rispa::daemon::Program* posted = program.get();
  mailbox.post_program(std::move(program));
  CHECK_FALSE(mailbox.successor_missing());  // handed over
  CHECK(mailbox.take_program(99) == nullptr);
  CHECK_FALSE(mailbox.successor_missing());  // put back, still there
  rispa::daemon::Program* taken = mailbox.take_program(100);
  CHECK(taken == posted);
  delete taken;
  CHECK(mailbox.successor_missing());
  mailbox.expect_successors(false);
  CHECK_FALSE(mailbox.successor_missing());
  // A newer program replaces one waiting for its period.
  auto later = std::make_unique<rispa::daemon::Program>();
  later->start_period = 500;
  mailbox.post_program(std::move(later));
  auto now = std::make_unique<rispa::daemon::Program>();
  rispa::daemon::Program* immediate = now.get();
  mailbox.post_program(std::move(now));
  taken = mailbox.take_program(1);
  CHECK(taken == immediate);
  delete taken;
}
