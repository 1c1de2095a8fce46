// systemd integration: READY=1 after self-test and WATCHDOG=1 from the running binary; the
// watchdog kicks stop as soon as the loop is unhealthy (safe state).

#include <catch2/catch.hpp>
#include <chrono>
#include <thread>

#include "notify_socket_listener.hpp"
#include "process.hpp"
#include "rispa/service/notifier.hpp"
#include "sim_rig.hpp"

using namespace std::chrono_literals;

TEST_CASE("rispad sends READY=1 after self-test and feeds the watchdog", "[daemon][systemd][e2e]") {
  rispa::testing::ScratchDir scratch;
  rispa::testing::NotifySocketListener listener;
  rispa::testing::Process rispad({RISPAD_PATH, "--config", std::string(RISPA_SOURCE_DIR) + "/config/sim.toml",
                                  "--duration", "2", "--socket", scratch.file("rispad.sock")},
                                 scratch.file("rispad"), listener.environment(200'000));
  // Keep receiving while it runs: a unix datagram queue holds only a few messages.
  int code = -1;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (!rispad.try_wait(code) && std::chrono::steady_clock::now() < deadline) (void)listener.receive(20ms);
  INFO(rispad.err());
  CHECK(code == 0);
  listener.drain(100ms);
  CHECK(listener.count("READY=1") == 1);
  const auto& received = listener.received();
  std::size_t ready_at = received.size();
  std::size_t first_kick = received.size();
  for (std::size_t i = 0; i < received.size(); ++i) {
    if (received[i].find("READY=1") != std::string::npos && ready_at == received.size()) ready_at = i;
    if (received[i].find("WATCHDOG=1") != std::string::npos && first_kick == received.size()) first_kick = i;
  }
  CHECK(ready_at < received.size());
  CHECK(first_kick < received.size());
  CHECK(listener.count("WATCHDOG=1") >= 5);  // every 100 ms (half of WatchdogSec) over ~2 s
  CHECK(listener.count("STOPPING=1") == 1);
}

TEST_CASE("the watchdog stops when the loop is unhealthy", "[daemon][systemd]") {
  rispa::testing::NotifySocketListener listener;
  listener.export_environment(40'000);  // kicks every 20 ms of real time
  rispa::service::Notifier notifier;
  REQUIRE(notifier.watchdog_enabled());
  rispa::daemon::LoopServices services;
  services.notifier = &notifier;
  rispa::testing::SimRig rig(R"({"type":"peristalsis","frequency_hz":0.5,"amplitude_mm":15})", services);
  const auto run_for = [&](std::chrono::milliseconds duration) {
    const auto end = std::chrono::steady_clock::now() + duration;
    while (std::chrono::steady_clock::now() < end) {
      rig.step();
      (void)listener.receive(2ms);  // drain as systemd would: the datagram queue is short
    }
  };
  run_for(300ms);
  listener.drain(50ms);
  const std::size_t healthy_kicks = listener.count("WATCHDOG=1");
  CHECK(healthy_kicks >= 5);
  rig.sim().board().estop().drive(true);
  rig.step();
  REQUIRE(rig.loop().state() == rispa::daemon::State::safe);
  listener.drain(50ms);
  const std::size_t at_fault = listener.count("WATCHDOG=1");
  run_for(300ms);
  listener.drain(50ms);
  CHECK(listener.count("WATCHDOG=1") == at_fault);
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
  ::unsetenv("WATCHDOG_PID");
}
