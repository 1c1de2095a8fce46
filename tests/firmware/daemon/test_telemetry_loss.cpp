// Telemetry that cannot be written: a full disk (/dev/full), the file-size limit, a pipe whose
// reader left or never reads. The daemon never hangs (virtual time waits for the writer, never for
// ever, and always sees SIGTERM), keeps the lost records apart from the queue drops, reports the
// write error once, and ends with exit 3 and a warning when the file misses records.

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <csignal>
#include <cstdio>
#include <string>

#include "rispad_instance.hpp"

using namespace std::chrono_literals;
using rispa::testing::Process;
using rispa::testing::RispadInstance;

namespace {

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

struct Counts {
  bool found = false;
  uint64_t written = 0, dropped = 0, lost = 0;
};

// The exit warning: "... is incomplete: W records written, D dropped (queue full), L lost to write errors".
// (sscanf, not std::regex: GCC 12 under ASan raises -Wmaybe-uninitialized inside <regex>, GCC bug 105329.)
Counts exit_counts(const std::string& err) {
  const auto at = err.find("is incomplete: ");
  if (at == std::string::npos) return {};
  unsigned long long written = 0, dropped = 0, lost = 0;
  int consumed = 0;
  const int fields =
      std::sscanf(err.c_str() + at,
                  "is incomplete: %llu records written, %llu dropped (queue full), %llu lost to write%n",
                  &written, &dropped, &lost, &consumed);
  if (fields != 3 || consumed == 0) return {};
  return {true, static_cast<uint64_t>(written), static_cast<uint64_t>(dropped), static_cast<uint64_t>(lost)};
}

std::vector<std::string> rispad_virtual(const std::string& socket, const std::string& telemetry,
                                        const std::string& duration) {
  return {RISPAD_PATH,  "--config", std::string(RISPA_SOURCE_DIR) + "/config/sim.toml",
          "--socket",   socket,     "--virtual-time",
          "--duration", duration,   "--telemetry",
          telemetry};
}

}  // namespace

TEST_CASE("virtual time with telemetry to /dev/full ends, says the records were lost, exits 3",
          "[daemon][telemetry][e2e]") {
  rispa::testing::ScratchDir scratch;
  Process rispad(rispad_virtual(scratch.file("s.sock"), "/dev/full", "5"), scratch.file("full"));
  const int code = rispad.wait_for(60000ms);
  const std::string err = rispad.err();
  INFO(err);
  CHECK(code == 3);
  CHECK(count(err, "telemetry: writing /dev/full failed (No space left on device)") ==
        1);  // once, not per record
  const Counts counts = exit_counts(err);
  REQUIRE(counts.found);
  CHECK(counts.written == 0);
  CHECK(counts.dropped == 0);  // virtual time waited for the writer: every record reached it
  CHECK(counts.lost >= 250);   // 5 s at 50 Hz
  CHECK(err.find("lost to write errors, header not written (No space left on device)") != std::string::npos);
}

TEST_CASE("real time with telemetry to /dev/full: status counts the lost records, exit 3 with a warning",
          "[daemon][telemetry][e2e]") {
  rispa::testing::ScratchDir scratch;
  RispadInstance rispad(scratch, "full", {"--telemetry", "/dev/full"});
  const auto status =
      rispad.wait_status([](const nlohmann::json& s) { return s["telemetry"].value("lost", 0) > 20; });
  INFO(status.dump());
  CHECK(status["state"] == "running");
  CHECK(status["telemetry"]["written"] == 0);
  CHECK(status["telemetry"]["header_failed"] == true);
  CHECK(status["telemetry"]["error"] == "No space left on device");
  CHECK(rispad.request({{"cmd", "stats"}})["telemetry_lost"].get<uint64_t>() > 20);
  rispad.process().signal(SIGTERM);
  CHECK(rispad.process().wait_for(5000ms) == 3);
  const std::string err = rispad.process().err();
  CHECK(count(err, "telemetry: writing /dev/full failed") == 1);
  CHECK(err.find("warning: telemetry /dev/full is incomplete: 0 records written") != std::string::npos);
}

TEST_CASE(
    "a file-size limit: the file holds exactly the records counted as written, whole lines only, exit 3",
    "[daemon][telemetry][e2e]") {
  rispa::testing::ScratchDir scratch;
  const std::string csv = scratch.file("t.csv");
  // ulimit -f 48: 48 KiB, the header (about 14 KiB) and about a hundred rows of the 250. SIGXFSZ is ignored,
  // the writes fail with EFBIG.
  auto args = rispad_virtual(scratch.file("s.sock"), csv, "5");
  args.insert(args.begin(), {"/bin/sh", "-c", "ulimit -f 48 && exec \"$@\"", "sh"});
  Process rispad(args, scratch.file("fsize"));
  const int code = rispad.wait_for(60000ms);
  const std::string err = rispad.err();
  INFO(err);
  CHECK(code == 3);
  const std::string text = rispa::testing::read_file(csv);
  REQUIRE(!text.empty());
  CHECK(text.back() == '\n');
  const std::size_t rows =
      count(text, "\n") - 1 - (count(text, "\n#") + 1);  // minus the column names and comments
  CHECK(rows > 10);
  const Counts counts = exit_counts(err);
  REQUIRE(counts.found);
  CHECK(counts.written == rows);
  CHECK(counts.dropped == 0);
  CHECK(counts.written + counts.lost >= 250);
  CHECK(err.find("lost to write errors (File too large)") != std::string::npos);
}

TEST_CASE("telemetry to a pipe whose reader exits: SIGPIPE does not kill, EPIPE counts the lost records",
          "[daemon][telemetry][signals][e2e]") {
  rispa::testing::ScratchDir scratch;
  const std::string fifo = scratch.file("t.fifo");
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  REQUIRE(reader >= 0);
  RispadInstance rispad(scratch, "pipe", {"--telemetry", fifo});
  rispad.wait_state("running");
  std::this_thread::sleep_for(200ms);
  ::close(reader);  // the reader exits
  const auto status =
      rispad.wait_status([](const nlohmann::json& s) { return s["telemetry"].value("lost", 0) > 5; });
  INFO(status.dump());
  CHECK(status["state"] == "running");
  CHECK(status["telemetry"]["written"].get<uint64_t>() > 0);
  CHECK(status["telemetry"]["error"] == "Broken pipe");
  rispad.process().signal(SIGTERM);
  CHECK(rispad.process().wait_for(5000ms) == 3);
  CHECK(rispad.process().err().find("lost to write errors (Broken pipe)") != std::string::npos);
}

TEST_CASE("virtual time with telemetry to a pipe nobody reads neither hangs nor ignores SIGTERM",
          "[daemon][telemetry][signals][e2e]") {
  rispa::testing::ScratchDir scratch;
  const std::string fifo = scratch.file("t.fifo");
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  const int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);  // open, never read
  REQUIRE(reader >= 0);
  Process rispad(rispad_virtual(scratch.file("s.sock"), fifo, "0"),
                 scratch.file("stalled"));  // until stopped
  // Until the pipe is full and the writer has given up on it (logged once).
  for (int i = 0; i < 3000 && rispad.err().find("telemetry: writing") == std::string::npos; ++i) {
    std::this_thread::sleep_for(10ms);
  }
  rispad.signal(SIGTERM);
  const int code = rispad.wait_for(10000ms);
  ::close(reader);
  INFO(rispad.err());
  CHECK(code == 3);
  CHECK(rispad.err().find("ended in state safe") != std::string::npos);
}
