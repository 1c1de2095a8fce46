// The subscription protocol in-process: the request's rate and fields, decimation to the rate, a slow
// subscriber decimated then dropped without holding the producer back, a vanished subscriber removed,
// the subscriber limit. (The allocation-free loop with subscribers: test_allocations.cpp; the socket
// and rispactl watch: test_subscribe_socket.cpp.)

#include <catch2/catch.hpp>
#include <chrono>
#include <memory>
#include <thread>

#include "rispa/daemon/subscriptions.hpp"
#include "subscriber.hpp"

using namespace rispa::daemon;
using rispa::testing::Subscriber;

namespace {

SubscriptionOptions options(std::size_t max_subscribers = 16) {
  SubscriptionOptions o;
  o.loop_hz = 50.0;
  o.hcs_count = 3;
  o.max_subscribers = max_subscribers;
  o.stall_timeout = std::chrono::milliseconds(300);
  o.poll_interval = std::chrono::milliseconds(2);
  return o;
}

// Publishes `count` records, record k with t_s = k * 0.02 and position 1 = k, paced by `pause`.
void publish(RecordBroadcast& ring, int count,
             std::chrono::microseconds pause = std::chrono::microseconds(200)) {
  for (int i = 0; i < count; ++i) {
    TelemetryRecord record;
    const auto k = ring.published();
    record.t_s = static_cast<double>(k) * 0.02;
    record.measured_mm[0] = static_cast<double>(k);
    ring.publish(record);
    std::this_thread::sleep_for(pause);
  }
}

}  // namespace

TEST_CASE("a subscribe request's rate, fields and status rate", "[daemon][subscribe]") {
  const auto all = parse_subscription(nlohmann::json::parse(R"({"cmd":"subscribe"})"), 50.0);
  CHECK(all.every == 1);
  CHECK(all.fields == subscription_fields());
  const auto ten = parse_subscription(
      nlohmann::json::parse(R"({"cmd":"subscribe","rate_hz":10,"fields":["command_kpa","position_mm"]})"),
      50.0);
  CHECK(ten.every == 5);
  CHECK(ten.fields == std::vector<std::string>{"position_mm", "command_kpa"});  // in the documented order
  CHECK(parse_subscription(nlohmann::json::parse(R"({"rate_hz":50})"), 50.0).every == 1);
  const auto refused = [](const char* request) {
    try {
      (void)parse_subscription(nlohmann::json::parse(request), 50.0);
    } catch (const std::invalid_argument& error) {
      return std::string(error.what());
    }
    return std::string("accepted");
  };
  CHECK(refused(R"({"rate_hz":51})") == "rate_hz lies in (0, 50] (the loop's rate)");
  CHECK(refused(R"({"rate_hz":0})") == "rate_hz lies in (0, 50] (the loop's rate)");
  CHECK(refused(R"({"rate_hz":"fast"})") == "rate_hz lies in (0, 50] (the loop's rate)");
  CHECK_THAT(refused(R"({"fields":["position_mm","colour"]})"),
             Catch::StartsWith("unknown field 'colour' (known: state,"));
  CHECK(refused(R"({"fields":"position_mm"})") == "fields is a list of names");
  CHECK(refused(R"({"status_hz":11})") == "status_hz lies in [0, 10] (0: no status lines)");
  CHECK(refused(R"({"rate":5})") == "unknown key 'rate'");
}

TEST_CASE("the broadcast ring hands out each record once and knows when it was overwritten",
          "[daemon][subscribe]") {
  auto ring = std::make_unique<RecordBroadcast>();
  CHECK_FALSE(ring->read(0));
  publish(*ring, 3, std::chrono::microseconds(0));
  REQUIRE(ring->read(2));
  CHECK(ring->read(2)->measured_mm[0] == 2.0);
  CHECK_FALSE(ring->read(3));  // not yet
  publish(*ring, static_cast<int>(RecordBroadcast::capacity()), std::chrono::microseconds(0));
  CHECK_FALSE(ring->read(2));  // overwritten
  CHECK(ring->read(RecordBroadcast::capacity() + 2)->measured_mm[0] ==
        static_cast<double>(RecordBroadcast::capacity() + 2));
}

TEST_CASE("a subscriber gets every N-th period with the fields it asked for", "[daemon][subscribe]") {
  auto ring = std::make_unique<RecordBroadcast>();
  SubscriptionServer server(
      *ring,
      [] {
        return nlohmann::json{{"state", "idle"}};
      },
      options());
  Subscriber every_fifth;
  server.add(every_fifth.give(),
             parse_subscription(
                 nlohmann::json::parse(R"({"rate_hz":10,"fields":["position_mm"],"status_hz":0})"), 50.0));
  const auto subscribed = every_fifth.next();
  REQUIRE(subscribed);
  CHECK((*subscribed)["type"] == "subscribed");
  CHECK((*subscribed)["rate_hz"] == 10.0);
  CHECK((*subscribed)["every"] == 5);
  std::thread producer([&] { publish(*ring, 200, std::chrono::microseconds(500)); });
  std::vector<uint64_t> seqs;
  while (auto sample = every_fifth.next_sample()) {
    CHECK(sample->size() == 5);  // type, seq, t_s, position_mm, skipped
    CHECK((*sample)["position_mm"].size() == 3);
    CHECK((*sample)["position_mm"][0] == (*sample)["seq"].get<double>());
    CHECK((*sample)["skipped"] == 0);
    seqs.push_back((*sample)["seq"]);
    if (seqs.size() == 30) break;
  }
  producer.join();
  REQUIRE(seqs.size() == 30);
  for (std::size_t i = 1; i < seqs.size(); ++i) CHECK(seqs[i] - seqs[i - 1] == 5);
}

TEST_CASE("status lines come at their own rate", "[daemon][subscribe]") {
  auto ring = std::make_unique<RecordBroadcast>();
  int calls = 0;
  SubscriptionServer server(
      *ring,
      [&calls] {
        return nlohmann::json{{"state", "idle"}, {"call", ++calls}};
      },
      options());
  Subscriber subscriber;
  server.add(subscriber.give(),
             parse_subscription(nlohmann::json::parse(R"({"rate_hz":1,"status_hz":10})"), 50.0));
  REQUIRE(subscriber.next());  // subscribed
  int statuses = 0;
  const auto start = std::chrono::steady_clock::now();
  while (statuses < 5) {
    const auto line = subscriber.next();
    REQUIRE(line);
    if ((*line)["type"] == "status") {
      CHECK((*line)["state"] == "idle");
      ++statuses;
    }
  }
  const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CHECK(took_s > 0.3);  // 10 Hz: five lines take 0.4 s, not one poll round each
}

TEST_CASE("a slow subscriber is decimated and never holds the loop back", "[daemon][subscribe]") {
  auto ring = std::make_unique<RecordBroadcast>();
  auto o = options();
  o.stall_timeout = std::chrono::seconds(10);
  SubscriptionServer server(*ring, nullptr, o);
  Subscriber reader;
  Subscriber sleeper;  // reads nothing while the records come
  server.add(reader.give(), parse_subscription(nlohmann::json::parse(R"({"status_hz":0})"), 50.0));
  server.add(sleeper.give(), parse_subscription(nlohmann::json::parse(R"({"status_hz":0})"), 50.0));
  REQUIRE(reader.next());
  // 4000 records at 2 kHz, 40 times the loop's rate: the sleeper's socket buffer and then its 64 KiB fill,
  // while a reader that reads keeps up even under ThreadSanitizer on a loaded machine (at 10 kHz it did not).
  const auto start = std::chrono::steady_clock::now();
  std::thread producer([&] { publish(*ring, 4000, std::chrono::microseconds(500)); });
  uint64_t last_seq = 0;
  int samples = 0;
  while (auto sample = reader.next_sample()) {
    ++samples;
    last_seq = (*sample)["seq"];
    if (last_seq + 1 >= 4000) break;
  }
  producer.join();
  const double produced_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CHECK(last_seq == 3999);  // the reader kept up to the end, the sleeper did not slow anything down
  CHECK(samples > 3000);
  CHECK(produced_s < 10.0);
  // The sleeper wakes up: what piled up, then (once drained) samples saying how many it missed.
  uint64_t before_gap = 0;
  uint64_t received = 0;
  std::optional<uint64_t> first;
  while (auto line = sleeper.next(std::chrono::milliseconds(300))) {
    if ((*line)["type"] != "sample") continue;
    before_gap = (*line)["seq"];
    if (!first) first = before_gap;
    ++received;
  }
  REQUIRE(first);
  CHECK(before_gap < 3000);
  std::thread more([&] { publish(*ring, 50, std::chrono::microseconds(1000)); });
  const auto after = sleeper.next_sample();
  more.join();
  REQUIRE(after);
  CHECK((*after)["seq"].get<uint64_t>() >= 4000);
  // Every period since the first it got is either a sample it got or counted as skipped.
  CHECK((*after)["skipped"].get<uint64_t>() == (*after)["seq"].get<uint64_t>() - *first + 1 - (received + 1));
  CHECK(server.subscribers() == 2);
}

TEST_CASE("a subscriber that takes nothing for the stall timeout is dropped", "[daemon][subscribe]") {
  auto ring = std::make_unique<RecordBroadcast>();
  SubscriptionServer server(*ring, nullptr, options());  // stall timeout 300 ms
  Subscriber reader;
  Subscriber sleeper;
  server.add(reader.give(), parse_subscription(nlohmann::json::parse(R"({"status_hz":0})"), 50.0));
  server.add(sleeper.give(), parse_subscription(nlohmann::json::parse(R"({"status_hz":0})"), 50.0));
  REQUIRE(reader.next());
  std::thread producer([&] { publish(*ring, 3000, std::chrono::microseconds(300)); });
  while (auto sample = reader.next_sample()) {
    if ((*sample)["seq"].get<uint64_t>() + 1 >= 3000) break;
  }
  producer.join();
  CHECK(server.subscribers() == 1);
  CHECK(server.dropped() == 1);
  CHECK(sleeper.closed(std::chrono::milliseconds(2000)));
}

TEST_CASE("a subscriber that hangs up is removed", "[daemon][subscribe]") {
  auto ring = std::make_unique<RecordBroadcast>();
  SubscriptionServer server(*ring, nullptr, options());
  Subscriber gone;
  server.add(gone.give(), parse_subscription(nlohmann::json::object(), 50.0));
  REQUIRE(gone.next());
  CHECK(server.subscribers() == 1);
  gone.hang_up();
  std::thread producer([&] { publish(*ring, 100, std::chrono::microseconds(1000)); });
  producer.join();
  CHECK(server.subscribers() == 0);
  CHECK(server.dropped() == 1);
}

TEST_CASE("beyond max_subscribers a subscription is refused with a reason", "[daemon][subscribe]") {
  auto ring = std::make_unique<RecordBroadcast>();
  SubscriptionServer server(*ring, nullptr, options(1));
  Subscriber first;
  Subscriber second;
  server.add(first.give(), parse_subscription(nlohmann::json::object(), 50.0));
  REQUIRE(first.next());
  server.add(second.give(), parse_subscription(nlohmann::json::object(), 50.0));
  const auto refused = second.next();
  REQUIRE(refused);
  CHECK((*refused)["ok"] == false);
  CHECK((*refused)["error"] == "too many subscribers (1 are streaming)");
  CHECK(second.closed(std::chrono::milliseconds(500)));
}

TEST_CASE("stop closes every subscriber's stream", "[daemon][subscribe]") {
  auto ring = std::make_unique<RecordBroadcast>();
  SubscriptionServer server(*ring, nullptr, options());
  Subscriber subscriber;
  server.add(subscriber.give(), parse_subscription(nlohmann::json::object(), 50.0));
  REQUIRE(subscriber.next());
  server.stop();
  CHECK(subscriber.closed(std::chrono::milliseconds(500)));
}
