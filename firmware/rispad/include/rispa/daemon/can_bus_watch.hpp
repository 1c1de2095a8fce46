#pragma once
// The CAN bus's diagnostics for stats and telemetry: the supervising thread reads them once a second from
// the kernel (rtnetlink; the simulated bus in simulation) and publishes them; the control thread copies the
// published values into each telemetry record. A warning line when the error counters climb while the bus
// is still error-active or error-warning: the one sign before it goes error-passive and bus-off, which the
// valve node driver reports as link faults (can_bus_off).

#include <cstdint>
#include <string>

#include "drivers/hal/can.hpp"
#include "drivers/hal/can_error_watch.hpp"
#include "drivers/hal/counter.hpp"

namespace rispa::daemon {

// Written by the supervising thread (CanBusWatch::poll), read by any thread.
struct PublishedCanBus {
  drivers::Published<drivers::CanBusState> state;
  drivers::Published<bool> counters_known;
  drivers::Published<uint16_t> tx_errors;
  drivers::Published<uint16_t> rx_errors;
  drivers::Published<int32_t> txqueuelen;  // -1: unknown
};

class CanBusWatch {
 public:
  static constexpr double kPollIntervalS = 1.0;

  CanBusWatch(drivers::CanBusMonitor& monitor, std::string interface, PublishedCanBus& published) noexcept
      : monitor_(&monitor), interface_(std::move(interface)), published_(&published) {}

  // One reading at now_s (seconds on any clock): published; returns the warning line to log, or "".
  std::string poll(double now_s);

 private:
  drivers::CanBusMonitor* monitor_;
  std::string interface_;
  PublishedCanBus* published_;
  drivers::CanErrorWatch errors_;
};

}  // namespace rispa::daemon
