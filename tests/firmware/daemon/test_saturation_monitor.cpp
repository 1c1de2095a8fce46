#include <array>
#include <catch2/catch.hpp>

#include "rispa/daemon/saturation_monitor.hpp"

using rispa::daemon::SaturationEvents;
using rispa::daemon::SaturationMonitor;

TEST_CASE("saturation monitor: time at the limit per channel, a warning and a fault once per stretch",
          "[daemon][saturation]") {
  SaturationMonitor monitor({50.0, 40.0}, {0.1, 0.2}, 0.02);  // warn after 5 periods, fault after 10
  const std::array<double, 2> at_limit{50.0, 39.0};
  SaturationEvents events;
  for (int k = 0; k < 4; ++k) {
    events = monitor.update(at_limit, true);
    CHECK(events.warn_hcs == 0);
  }
  events = monitor.update(at_limit, true);  // 5 periods: 0.1 s
  CHECK(events.warn_hcs == 1);
  CHECK(events.stretch_s == Approx(0.1));
  CHECK(events.fault_hcs == 0);
  for (int k = 0; k < 4; ++k) CHECK(monitor.update(at_limit, true).warn_hcs == 0);  // once per stretch
  events = monitor.update(at_limit, true);                                          // 10 periods: 0.2 s
  CHECK(events.fault_hcs == 1);
  CHECK(monitor.saturated_s(0) == Approx(0.2));
  CHECK(monitor.saturated_s(1) == 0.0);  // 39 kPa is below its 40 kPa limit

  // Below the limit the stretch ends, the total stays; a new stretch warns again.
  (void)monitor.update(std::array<double, 2>{49.0, 40.0}, true);
  CHECK(monitor.stretch_s(0) == 0.0);
  CHECK(monitor.stretch_s(1) == Approx(0.02));
  CHECK(monitor.saturated_s(0) == Approx(0.2));
  for (int k = 0; k < 4; ++k) (void)monitor.update(at_limit, true);
  CHECK(monitor.update(at_limit, true).warn_hcs == 1);
  // Not actuating (vented, idle): no channel is at its limit, whatever was commanded.
  (void)monitor.update(at_limit, false);
  CHECK(monitor.stretch_s(0) == 0.0);
  CHECK(monitor.saturated_s(0) == Approx(0.3));
}

TEST_CASE("saturation monitor: thresholds of 0 never report", "[daemon][saturation]") {
  SaturationMonitor monitor({50.0}, {0.0, 0.0}, 0.02);
  const std::array<double, 1> at_limit{50.0};
  for (int k = 0; k < 1000; ++k) {
    const SaturationEvents events = monitor.update(at_limit, true);
    CHECK(events.warn_hcs == 0);
    CHECK(events.fault_hcs == 0);
  }
  CHECK(monitor.saturated_s(0) == Approx(20.0));
}
