#include "rispa/daemon/can_bus_watch.hpp"

namespace rispa::daemon {

std::string CanBusWatch::poll(double now_s) {
  const drivers::CanBusDiagnostics reading = monitor_->read();
  published_->state.set(reading.state);
  published_->counters_known.set(reading.counters_known);
  published_->tx_errors.set(reading.tx_errors);
  published_->rx_errors.set(reading.rx_errors);
  published_->txqueuelen.set(reading.txqueuelen);
  if (!errors_.update(reading, now_s)) return "";
  return "warning: CAN " + interface_ + ": error counters climbing (transmit " +
         std::to_string(reading.tx_errors) + ", receive " + std::to_string(reading.rx_errors) + ", state " +
         std::string(drivers::to_string(reading.state)) +
         "): the bus goes error-passive at 128 and bus-off at 256 (check wiring, termination, bit rate)";
}

}  // namespace rispa::daemon
