// `subscribe` through the running rispad (real time, simulated rig): the connection leaves the command
// server (16 subscribers take no client slot: the operator's commands still get full connections),
// samples at the requested rate, clear errors for bad requests; rispactl watch; and the stream ends when
// rispad does (the subscriber sees EOF, never a silent stale stream).

#include <catch2/catch.hpp>
#include <chrono>
#include <csignal>
#include <memory>
#include <thread>
#include <vector>

#include "rispactl_run.hpp"
#include "rispad_instance.hpp"

using nlohmann::json;
using rispa::service::CommandClient;

namespace {

std::unique_ptr<CommandClient> subscribe(const std::string& socket, const json& request, json& reply) {
  auto client = std::make_unique<CommandClient>(socket);
  reply = client->request(request);
  return client;
}

json next_sample(CommandClient& client) {
  for (;;) {
    json line = json::parse(client.read_reply_line());
    if (line["type"] == "sample") return line;
  }
}

}  // namespace

TEST_CASE("subscribe: samples at the rate, off the client slots, ended with rispad", "[daemon][subscribe]") {
  rispa::testing::ScratchDir scratch;
  rispa::testing::RispadInstance rispad(scratch, "sub");
  REQUIRE(rispad.wait_state("running").value("state", "") == "running");

  json reply;
  auto ten = subscribe(rispad.socket(),
                       {{"cmd", "subscribe"}, {"rate_hz", 10}, {"fields", {"position_mm", "state"}}}, reply);
  CHECK(reply["ok"] == true);
  CHECK(reply["every"] == 5);
  CHECK(reply["hcs"] == 5);
  const json first = next_sample(*ten);
  const json second = next_sample(*ten);
  CHECK(second["seq"].get<uint64_t>() - first["seq"].get<uint64_t>() == 5);
  CHECK(first["position_mm"].size() == 5);
  CHECK(first["state"] == "running");
  CHECK_FALSE(first.contains("command_kpa"));

  (void)subscribe(rispad.socket(), {{"cmd", "subscribe"}, {"rate_hz", 500}}, reply);
  CHECK(reply["error"] == "rate_hz lies in (0, 50] (the loop's rate)");
  (void)subscribe(rispad.socket(), {{"cmd", "subscribe"}, {"fields", {"colour"}}}, reply);
  CHECK_THAT(reply["error"].get<std::string>(), Catch::StartsWith("unknown field 'colour'"));

  // 15 more subscribers (16 streaming, the limit): the command server's 16 client slots are all still free
  // (the instance's own connection and 15 more each get a full slot, not a reserve one).
  std::vector<std::unique_ptr<CommandClient>> more;
  for (int i = 0; i < 15; ++i) {
    more.push_back(subscribe(rispad.socket(), {{"cmd", "subscribe"}, {"rate_hz", 50}}, reply));
    REQUIRE(reply["ok"] == true);
  }
  (void)subscribe(rispad.socket(), {{"cmd", "subscribe"}}, reply);
  CHECK(reply["error"] == "too many subscribers (16 are streaming)");
  std::vector<std::unique_ptr<CommandClient>> clients;
  for (int i = 0; i < 15; ++i) {
    clients.push_back(std::make_unique<CommandClient>(rispad.socket()));
    CHECK(clients.back()->request({{"cmd", "stats"}})["ok"] == true);  // stats: not a reserve-slot command
  }
  clients.clear();
  more.clear();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the hang-ups are seen

  const auto watch = rispa::testing::rispactl(
      rispad.socket(), "watch --rate 25 --fields position_mm --count 3", scratch.file("watch.out"));
  CHECK(watch.code == 0);
  CHECK(std::count(watch.out.begin(), watch.out.end(), '\n') >= 4);  // subscribed + 3 samples (+ status)
  CHECK_THAT(watch.out, Catch::Contains("\"type\":\"subscribed\"") && Catch::Contains("\"type\":\"sample\""));

  rispad.process().signal(SIGTERM);
  CHECK(rispad.process().wait_for(std::chrono::seconds(10)) == 0);
  CHECK_THROWS_WITH(
      [&] {
        for (;;) (void)ten->read_reply_line();
      }(),
      "connection closed by rispad");
}
