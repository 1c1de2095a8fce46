// rispa-web's pure parts: who may read and control (access.hpp), the listen address, and the history
// window (history.hpp) that a reload or a second browser is served from.

#include <catch2/catch.hpp>

#include "access.hpp"
#include "history.hpp"

using namespace rispa::web;

TEST_CASE("control needs the exact token; an empty token never matches", "[web]") {
  CHECK(token_matches("0123456789abcdef", "0123456789abcdef"));
  CHECK_FALSE(token_matches("0123456789abcdef", "0123456789abcdeF"));
  CHECK_FALSE(token_matches("0123456789abcdef", "0123456789abcde"));
  CHECK_FALSE(token_matches("0123456789abcdef", ""));
  CHECK_FALSE(token_matches("", ""));  // no token file: every control action is refused
}

TEST_CASE("the read-only view needs no token only from loopback naming a loopback host", "[web]") {
  CHECK(may_read("secret-token-123", "", "127.0.0.1", "127.0.0.1:8080"));
  CHECK(may_read("secret-token-123", "", "::1", "[::1]:8080"));
  CHECK(may_read("secret-token-123", "", "127.0.0.1", "localhost:8080"));
  CHECK_FALSE(may_read("secret-token-123", "", "192.168.1.20", "192.168.1.5:8080"));
  CHECK_FALSE(may_read("secret-token-123", "", "127.0.0.1", "evil.example:8080"));  // DNS rebinding
  CHECK(may_read("secret-token-123", "secret-token-123", "192.168.1.20", "192.168.1.5:8080"));
  CHECK_FALSE(may_read("", "", "192.168.1.20", "board:8080"));
}

TEST_CASE("the listen address is HOST:PORT", "[web]") {
  CHECK(parse_listen("127.0.0.1:8080").host == "127.0.0.1");
  CHECK(parse_listen("127.0.0.1:8080").port == 8080);
  CHECK(parse_listen("[::1]:9000").host == "::1");
  CHECK_THROWS_WITH(parse_listen("8080"), "--listen is HOST:PORT, e.g. 127.0.0.1:8080");
  CHECK_THROWS_WITH(parse_listen("host:80x"), "--listen: the port is a number in 1..65535");
  CHECK_THROWS_WITH(parse_listen("host:70000"), "--listen: the port is a number in 1..65535");
  CHECK_THROWS_WITH(parse_listen(":80"), "--listen needs a host, e.g. 127.0.0.1:8080");
}

namespace {
Sample sample(uint64_t seq) {
  Sample s;
  s.seq = seq;
  s.t_s = static_cast<double>(seq) * 0.1;
  s.state = "running";
  s.position_mm = {1.0, 2.0};
  s.reference_mm = {1.5, 2.5};
  s.command_kpa = {10.0, 20.0};
  s.pressure_kpa = {9.0, 19.0};
  return s;
}
}  // namespace

TEST_CASE("the history keeps its window, serves what is new, and forgets a restarted rispad", "[web]") {
  History history(60.0, 10.0);  // 601 samples
  history.set_connected(true, 2);
  for (uint64_t seq = 1; seq <= 1000; ++seq) history.add(sample(seq));
  auto all = history.wait(0, 0, std::chrono::milliseconds(0));
  REQUIRE(all.samples.size() == 601);
  CHECK(all.samples.front()["seq"] == 400);
  CHECK(all.last_seq == 1000);
  history.add(sample(1001));  // the window now starts at 401
  const auto next = history.wait(all.version, 1000, std::chrono::milliseconds(1000));
  REQUIRE(next.samples.size() == 1);
  CHECK(next.samples[0]["seq"] == 1001);
  CHECK_THAT(history.csv(), Catch::StartsWith("t_s,state,pos_mm1,pos_mm2,ref_mm1,ref_mm2,cmd_kpa1,cmd_kpa2,"
                                              "p_kpa1,p_kpa2\n40.100,running,1,2,1.5,2.5,10,20,9,19\n"));
  history.add(sample(5));  // rispad restarted: numbering from the start again
  CHECK(history.wait(0, 0, std::chrono::milliseconds(0)).samples.size() == 1);
}

TEST_CASE("disconnected, the history shows no status at all", "[web]") {
  History history(60.0, 10.0);
  history.set_connected(true, 2);
  history.set_status({{"state", "running"}});
  CHECK(history.wait(0, 0, std::chrono::milliseconds(0)).status["state"] == "running");
  history.set_connected(false);
  const auto view = history.wait(0, 0, std::chrono::milliseconds(0));
  CHECK_FALSE(view.connected);
  CHECK(view.status.is_null());
}

TEST_CASE("a subscription's sample line becomes a history sample", "[web]") {
  const auto line = nlohmann::json::parse(
      R"({"type":"sample","seq":7,"t_s":0.14,"state":"idle","position_mm":[1],"reference_mm":[2],)"
      R"("command_kpa":[3],"pressure_kpa":[4],"latency_us":55.5,"exec_us":120,"skipped":0})");
  const Sample s = sample_from_json(line);
  CHECK(s.seq == 7);
  CHECK(s.position_mm == std::vector<double>{1.0});
  CHECK(s.latency_us == 55.5);
  CHECK_THROWS_AS(sample_from_json(nlohmann::json::parse(R"({"seq":1})")), nlohmann::json::exception);
}
