// Program and stream churn over the socket against the running binary, from several clients at
// once, with status and stats polled alongside: every program switch retires the old one through the
// mailbox's SPSC ring to the one thread that frees it. Built with ThreadSanitizer (scripts/test's
// build-tsan), a second consumer of that ring or any other race between the socket, main and
// control threads ends rispad with a report (halt_on_error=1), which fails the exit-code check.

#include <atomic>
#include <catch2/catch.hpp>
#include <csignal>
#include <string>
#include <thread>
#include <vector>

#include "rispad_instance.hpp"

using namespace std::chrono_literals;
using nlohmann::json;

TEST_CASE("program and stream churn from several clients: no race, no lost reply, clean exit",
          "[daemon][socket][e2e]") {
  rispa::testing::ScratchDir scratch;
  rispa::testing::RispadInstance rispad(scratch, "churn");
  REQUIRE(rispad.wait_state("running")["state"] == "running");
  const std::vector<json> requests = {
      {{"cmd", "stream"}, {"z_mm", {4}}, {"time_s", 0.1}},
      {{"cmd", "program"}, {"type", "regulation"}, {"target_mm", {6}}, {"time_s", 0.5}},
      {{"cmd", "stream"}, {"z_mm", {2, 3, 4, 5, 6}}, {"time_s", 0.05}},
      {{"cmd", "program"}, {"type", "peristalsis"}, {"frequency_hz", 0.5}, {"amplitude_mm", 5}},
      {{"cmd", "stop"}},
      {{"cmd", "arm"}},
      {{"cmd", "status"}},
      {{"cmd", "stats"}},
  };
  // Each client churns for 3 s and at least through every request type twice: under ThreadSanitizer on a
  // loaded machine a plan build takes long, and 3 s may be only a few requests. Every one is answered.
  const std::size_t per_client = 2 * requests.size();
  const auto end = std::chrono::steady_clock::now() + 3s;
  std::atomic<std::size_t> sent{0};
  std::atomic<std::size_t> replies{0};
  std::atomic<int> failures{0};
  std::vector<std::thread> clients;
  for (std::size_t k = 0; k < 3; ++k) {
    clients.emplace_back([&, k] {
      try {
        rispa::service::CommandClient client(rispad.socket());
        for (std::size_t i = k; i < k + per_client || std::chrono::steady_clock::now() < end; ++i) {
          ++sent;
          const json reply = client.request(requests[i % requests.size()]);
          if (reply.contains("ok")) ++replies;
        }
      } catch (const std::exception&) {
        ++failures;
      }
    });
  }
  for (auto& client : clients) client.join();
  CHECK(failures == 0);
  CHECK(sent >= 3 * per_client);
  CHECK(replies == sent);
  const json status = rispad.request({{"cmd", "status"}});
  CHECK(status["state"] != "safe");
  rispad.process().signal(SIGTERM);
  const int code = rispad.process().wait_for(10000ms);
  const std::string err = rispad.process().err();
  INFO(err);
  CHECK(code == 0);
  CHECK(err.find("Sanitizer") == std::string::npos);
  CHECK(err.find("ended in state safe") != std::string::npos);
}
