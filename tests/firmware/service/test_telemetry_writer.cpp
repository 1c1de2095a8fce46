#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>

#include "alloc_counter.hpp"
#include "rispa/service/telemetry_writer.hpp"
#include "test_helpers.hpp"

using rispa::service::CsvFormat;
using rispa::service::TelemetryWriter;

namespace {

struct Record {
  int64_t tick = 0;
  double z_mm = 0.0;
};

CsvFormat<Record> record_format() {
  return {"tick,z_mm", [](const Record& r, std::string& line) {
            char text[64];
            std::snprintf(text, sizeof(text), "%lld,%.3f", static_cast<long long>(r.tick), r.z_mm);
            line += text;
          }};
}

}  // namespace

TEST_CASE("telemetry writer writes the header and every queued record on stop") {
  rispa::testing::ScratchDir dir;
  const std::string path = dir.file("run.csv");
  auto writer = std::make_unique<TelemetryWriter<Record, 1024>>(path, record_format());
  for (int64_t i = 0; i < 500; ++i) REQUIRE(writer->push(Record{i, 0.5 * static_cast<double>(i)}));
  writer->stop();  // right away: what is queued must still reach the file
  const auto lines = rispa::testing::read_lines(path);
  REQUIRE(lines.size() == 501);
  CHECK(lines[0] == "tick,z_mm");
  CHECK(lines[1] == "0,0.000");
  CHECK(lines[500] == "499,249.500");
  CHECK(writer->written() == 500);
  CHECK(writer->dropped() == 0);
}

TEST_CASE("telemetry writer drops and counts when full, never blocking the producer") {
  rispa::testing::ScratchDir dir;
  const std::string path = dir.file("run.csv");
  auto writer =
      std::make_unique<TelemetryWriter<Record, 8>>(path, record_format(), std::chrono::milliseconds(50));
  constexpr int kPushes = 20'000;
  const auto start = std::chrono::steady_clock::now();
  int accepted = 0;
  for (int i = 0; i < kPushes; ++i) accepted += writer->push(Record{i, 0.0}) ? 1 : 0;
  const auto elapsed = std::chrono::steady_clock::now() - start;
  writer->stop();
  CHECK(elapsed < std::chrono::milliseconds(200));  // pushing never waited for the disk
  CHECK(writer->dropped() > 0);
  CHECK(writer->dropped() + static_cast<uint64_t>(accepted) == kPushes);
  CHECK(writer->written() == static_cast<uint64_t>(accepted));
  CHECK(rispa::testing::read_lines(path).size() == static_cast<std::size_t>(accepted) + 1);
}

TEST_CASE("telemetry push does not allocate on the producer thread") {
  rispa::testing::ScratchDir dir;
  auto writer = std::make_unique<TelemetryWriter<Record, 4096>>(dir.file("run.csv"), record_format());
  rispa::testing::AllocationCounter counter;
  for (int64_t i = 0; i < 10'000; ++i) writer->push(Record{i, 1.0});
  CHECK(counter.allocations() == 0);
  writer->stop();
}

TEST_CASE("telemetry writer survives a throwing formatter and reports an unwritable path") {
  rispa::testing::ScratchDir dir;
  CsvFormat<Record> picky{"tick", [](const Record& r, std::string& line) {
                            if (r.tick == 1) throw std::runtime_error("bad record");
                            line += std::to_string(r.tick);
                          }};
  auto writer = std::make_unique<TelemetryWriter<Record, 16>>(dir.file("run.csv"), picky);
  for (int64_t i = 0; i < 3; ++i) writer->push(Record{i, 0.0});
  writer->stop();
  CHECK(writer->lost() == 1);
  CHECK(rispa::testing::read_lines(dir.file("run.csv")) == std::vector<std::string>{"tick", "0", "2"});

  using Writer = TelemetryWriter<Record, 16>;
  CHECK_THROWS_AS(std::make_unique<Writer>(dir.file("missing/run.csv"), record_format()), std::system_error);
}

TEST_CASE("telemetry writer counts records lost to a full disk apart from drops and the header") {
  auto writer = std::make_unique<TelemetryWriter<Record, 64>>("/dev/full", record_format());
  for (int64_t i = 0; i < 10; ++i) REQUIRE(writer->push(Record{i, 0.0}));
  writer->stop();
  CHECK(writer->header_failed());
  CHECK(writer->written() == 0);
  CHECK(writer->lost() == 10);
  CHECK(writer->dropped() == 0);
  CHECK(writer->queued() == 0);
  CHECK(writer->last_error() == ENOSPC);
}

TEST_CASE("telemetry writer to a pipe whose reader left: EPIPE, records counted as lost") {
  rispa::testing::ScratchDir dir;
  const std::string fifo = dir.file("telemetry.fifo");
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  // Without a reader a FIFO is refused at once (no blocking open).
  using Writer = TelemetryWriter<Record, 64>;
  CHECK_THROWS_AS(std::make_unique<Writer>(fifo, record_format()), std::system_error);
  const int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  REQUIRE(reader >= 0);
  auto writer = std::make_unique<Writer>(fifo, record_format(), std::chrono::milliseconds(1));
  REQUIRE(writer->push(Record{0, 0.0}));
  while (writer->written() != 1) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ::close(reader);
  struct sigaction ignore {
  }, previous{};  // as rispad does: SIGPIPE ignored, the write fails with EPIPE
  ignore.sa_handler = SIG_IGN;
  REQUIRE(::sigaction(SIGPIPE, &ignore, &previous) == 0);
  for (int64_t i = 1; i < 5; ++i) REQUIRE(writer->push(Record{i, 0.0}));
  writer->stop();
  ::sigaction(SIGPIPE, &previous, nullptr);
  CHECK(writer->written() == 1);
  CHECK(writer->lost() == 4);
  CHECK(writer->last_error() == EPIPE);
}

TEST_CASE("telemetry writer to a pipe nobody reads: lines are lost after the stall limit, stop() returns") {
  rispa::testing::ScratchDir dir;
  const std::string fifo = dir.file("telemetry.fifo");
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  const int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);  // open, never read
  REQUIRE(reader >= 0);
  auto writer =
      std::make_unique<TelemetryWriter<Record, 8192>>(fifo, record_format(), std::chrono::milliseconds(1));
  constexpr int64_t kRecords = 8000;  // about 80 kB: more than the 64 kB pipe holds
  for (int64_t i = 0; i < kRecords; ++i) REQUIRE(writer->push(Record{i, 0.0}));
  const auto start = std::chrono::steady_clock::now();
  writer->stop();
  CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(10));
  CHECK(writer->lost() > 0);
  CHECK(writer->written() + writer->lost() == static_cast<uint64_t>(kRecords));
  CHECK(writer->last_error() == EAGAIN);
  ::close(reader);
}

TEST_CASE("telemetry writer every = 3: a line per third record, observe sees them all, the preamble first") {
  rispa::testing::ScratchDir dir;
  CsvFormat<Record> format = record_format();
  int64_t observed = 0;
  format.observe = [&observed](const Record&) { ++observed; };
  format.every = 3;
  format.preamble = "# made by = \"test\"\n";
  auto writer = std::make_unique<TelemetryWriter<Record, 64>>(dir.file("run.csv"), format);
  for (int64_t i = 0; i < 10; ++i) REQUIRE(writer->push(Record{i, 0.0}));
  writer->stop();
  CHECK(observed == 10);
  CHECK(writer->written() == 4);
  CHECK(writer->decimated() == 6);
  CHECK(rispa::testing::read_lines(dir.file("run.csv")) ==
        std::vector<std::string>{"# made by = \"test\"", "tick,z_mm", "0,0.000", "3,0.000", "6,0.000",
                                 "9,0.000"});
}

TEST_CASE("telemetry writer rotating every 4 rows: numbered files, each with its header, no row lost") {
  rispa::testing::ScratchDir dir;
  CsvFormat<Record> format = record_format();
  format.rotate_rows = 4;
  const std::string path = dir.file("run.csv");
  auto writer = std::make_unique<TelemetryWriter<Record, 64>>(path, format);
  for (int64_t i = 0; i < 10; ++i) REQUIRE(writer->push(Record{i, 0.0}));
  writer->stop();
  CHECK(writer->files() == 3);
  CHECK(rispa::service::sequence_path(path, 2) == dir.file("run-0002.csv"));
  CHECK(rispa::service::sequence_path("/a.b/run", 3) == "/a.b/run-0003");
  CHECK(rispa::service::sequence_path("x/.hidden.csv.zst", 2) == "x/.hidden-0002.csv.zst");
  CHECK(rispa::testing::read_lines(rispa::service::sequence_path(path, 3)) ==
        std::vector<std::string>{"# file.sequence = 3", "tick,z_mm", "8,0.000", "9,0.000"});
  std::size_t rows = 0;
  for (uint64_t sequence = 1; sequence <= 3; ++sequence) {
    rows += rispa::testing::read_lines(rispa::service::sequence_path(path, sequence)).size() - 2;
  }
  CHECK(rows == 10);
  CHECK(writer->written() == 10);
}
