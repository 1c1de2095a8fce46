#include <catch2/catch.hpp>
#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <system_error>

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
  rispa::testing::TempDir dir;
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
  rispa::testing::TempDir dir;
  const std::string path = dir.file("run.csv");
  auto writer = std::make_unique<TelemetryWriter<Record, 8>>(path, record_format(), std::chrono::milliseconds(50));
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
  rispa::testing::TempDir dir;
  auto writer = std::make_unique<TelemetryWriter<Record, 4096>>(dir.file("run.csv"), record_format());
  rispa::testing::AllocationCounter counter;
  for (int64_t i = 0; i < 10'000; ++i) writer->push(Record{i, 1.0});
  CHECK(counter.allocations() == 0);
  writer->stop();
}

TEST_CASE("telemetry writer survives a throwing formatter and reports an unwritable path") {
  rispa::testing::TempDir dir;
  CsvFormat<Record> picky{"tick", [](const Record& r, std::string& line) {
                            if (r.tick == 1) throw std::runtime_error("bad record");
                            line += std::to_string(r.tick);
                          }};
  auto writer = std::make_unique<TelemetryWriter<Record, 16>>(dir.file("run.csv"), picky);
  for (int64_t i = 0; i < 3; ++i) writer->push(Record{i, 0.0});
  writer->stop();
  CHECK(writer->write_errors() == 1);
  CHECK(rispa::testing::read_lines(dir.file("run.csv")) == std::vector<std::string>{"tick", "0", "2"});

  using Writer = TelemetryWriter<Record, 16>;
  CHECK_THROWS_AS(std::make_unique<Writer>(dir.file("missing/run.csv"), record_format()), std::system_error);
}
