#include <catch2/catch.hpp>
#include <mutex>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "rispa/service/log_channel.hpp"

using rispa::service::LogChannel;
using rispa::service::LogEvent;
using rispa::service::LogMessage;
using rispa::service::Severity;

namespace {

constexpr LogMessage kOverrun{Severity::warning, "control cycle overran", {"exec_us", "period_us"}, true};
constexpr LogMessage kArmed{Severity::notice, "armed", {}, false};
constexpr int64_t kSecond = 1'000'000'000;

struct Collector {
  std::mutex mutex;
  std::vector<std::string> lines;
  rispa::service::LogSink sink() {
    return [this](Severity, const std::string& line) {
      const std::lock_guard lock(mutex);
      lines.push_back(line);
    };
  }
};

}  // namespace

TEST_CASE("log events are formatted with their field names off the control thread") {
  const LogEvent event{&kOverrun, 0, {23456.0, 20000.0, 0.0, 0.0}};
  CHECK(rispa::service::format_event(event) ==
        "warning: control cycle overran exec_us=23456 period_us=20000");
  CHECK(rispa::service::format_event(LogEvent{&kArmed, 0, {}}) == "notice: armed");
}

TEST_CASE("rate-limited events print once per interval with the suppressed count") {
  Collector out;
  LogChannel log(out.sink());
  for (int i = 0; i < 100; ++i)
    REQUIRE(log.post_at(i * 5'000'000, kOverrun, {25000.0, 20000.0}));  // 0.5 s burst
  log.post_at(100, kArmed);
  CHECK(log.process(kSecond / 2) == 2);
  REQUIRE(out.lines.size() == 2);
  CHECK(out.lines[0] == "warning: control cycle overran exec_us=25000 period_us=20000");
  CHECK(out.lines[1] == "notice: armed");

  // The next overran cycle after the interval carries the count of the 99 held back.
  log.post_at(kSecond + kSecond / 5, kOverrun, {30000.0, 20000.0});
  CHECK(log.process(kSecond + kSecond / 5) == 1);
  CHECK(out.lines[2] ==
        "warning: control cycle overran exec_us=30000 period_us=20000 (99 similar suppressed in 1.2 s)");

  // A burst that stops still gets its count printed once the interval has passed.
  for (int i = 1; i <= 5; ++i) log.post_at(kSecond + kSecond / 5 + i, kOverrun, {1.0, 2.0});
  CHECK(log.process(kSecond + kSecond / 2) == 0);
  CHECK(log.process(3 * kSecond) == 1);
  CHECK(out.lines[3] == "warning: control cycle overran: 5 more suppressed");
  CHECK(log.dropped() == 0);
}

TEST_CASE("log posting never blocks: a full channel drops and counts, without allocating") {
  Collector out;
  LogChannel log(out.sink());
  rispa::testing::AllocationCounter counter;
  int accepted = 0;
  for (int i = 0; i < 1000; ++i) accepted += log.post(kArmed, {static_cast<double>(i)}) ? 1 : 0;
  CHECK(counter.allocations() == 0);
  CHECK(accepted == static_cast<int>(LogChannel::kCapacity));
  CHECK(log.dropped() == 1000 - LogChannel::kCapacity);
  log.stop();
  CHECK(out.lines.size() == LogChannel::kCapacity);
}

TEST_CASE("log thread writes everything posted before stop") {
  Collector out;
  LogChannel log(out.sink());
  log.start(1);
  for (int i = 0; i < 50; ++i) log.post(kArmed);
  log.post(kOverrun, {1.0, 2.0});
  log.post(kOverrun, {1.0, 2.0});  // suppressed now, reported at stop
  log.stop();
  REQUIRE(out.lines.size() == 52);
  CHECK(out.lines.back() == "warning: control cycle overran: 1 more suppressed");
}
