#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cstdlib>

#include "alloc_counter.hpp"
#include "notify_socket_listener.hpp"
#include "rispa/service/notifier.hpp"

using namespace std::chrono_literals;
using rispa::service::Notifier;
using rispa::testing::NotifySocketListener;

TEST_CASE("notifier is a quiet no-op outside systemd") {
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
  Notifier notifier;
  CHECK_FALSE(notifier.watchdog_enabled());
  CHECK_FALSE(notifier.ready());
  CHECK_FALSE(notifier.kick_watchdog(0));
  CHECK(notifier.watchdog_kicks() == 0);
}

TEST_CASE("notifier sends READY, STATUS, STOPPING and rate-limited WATCHDOG to NOTIFY_SOCKET") {
  NotifySocketListener listener;
  listener.export_environment(2'000'000);  // WatchdogSec=2
  Notifier notifier;
  REQUIRE(notifier.watchdog_enabled());
  CHECK(notifier.watchdog_interval_ns() == 1'000'000'000);  // half of WatchdogSec

  CHECK(notifier.ready());
  CHECK(listener.wait_for("READY=1", 2s));
  CHECK(notifier.status("armed\npattern=peristalsis"));
  CHECK(listener.wait_for("STATUS=armed pattern=peristalsis", 2s));

  constexpr int64_t t0 = 5'000'000'000;
  rispa::testing::AllocationCounter counter;
  CHECK(notifier.kick_watchdog(t0));                     // first kick goes out at once
  CHECK_FALSE(notifier.kick_watchdog(t0 + 20'000'000));  // every period asks; at most one per interval
  CHECK_FALSE(notifier.kick_watchdog(t0 + 999'000'000));
  CHECK(notifier.kick_watchdog(t0 + 1'000'000'000));
  CHECK(counter.allocations() == 0);
  CHECK(notifier.watchdog_kicks() == 2);
  CHECK(listener.wait_for("WATCHDOG=1", 2s));
  CHECK(listener.wait_for("WATCHDOG=1", 2s));
  CHECK(notifier.stopping());
  CHECK(listener.wait_for("STOPPING=1", 2s));
  listener.drain(50ms);
  CHECK(listener.count("WATCHDOG=1") == 2);
}

TEST_CASE("watchdog stays off when WATCHDOG_PID names another process") {
  NotifySocketListener listener;
  listener.export_environment(2'000'000);
  ::setenv("WATCHDOG_PID", std::to_string(::getpid() + 1).c_str(), 1);
  Notifier notifier;
  CHECK_FALSE(notifier.watchdog_enabled());
  CHECK_FALSE(notifier.kick_watchdog(0));
  CHECK(notifier.ready());  // notifications still work
  CHECK(listener.wait_for("READY=1", 2s));
}

TEST_CASE("a watchdog kick never blocks when nobody reads the notify socket") {
  NotifySocketListener listener;  // never read in this test: its datagram queue fills up
  listener.export_environment(2'000'000);
  Notifier notifier;
  REQUIRE(notifier.watchdog_enabled());
  const auto start = std::chrono::steady_clock::now();
  int sent = 0;
  for (int i = 0; i < 2000; ++i) sent += notifier.kick_watchdog(int64_t{i} * 1'000'000'000) ? 1 : 0;
  // The queue holds some kicks, then sendto fails with EAGAIN instead of stalling the control thread.
  CHECK(sent > 0);
  CHECK(sent < 2000);
  CHECK(std::chrono::steady_clock::now() - start < 2s);
}
