#include "drivers/sim/sim_can_bus.hpp"

#include <algorithm>

#include "drivers/valve_node/protocol.hpp"

namespace rispa::drivers::sim {

IoStatus SimCanBus::send(const CanFrame& frame) noexcept {
  if (enobufs_next_ > 0) {
    --enobufs_next_;
    return IoStatus::no_buffer;
  }
  // A bus-off controller transmits nothing; the kernel's queue fills and writes fail with ENOBUFS.
  if (bus_off_) return IoStatus::no_buffer;
  ++sent_;
  for (std::size_t i = 0; i < kTrackedIds; ++i) {
    if (!last_sent_valid_[i] || last_sent_[i].id == frame.id) {
      last_sent_[i] = frame;
      last_sent_valid_[i] = true;
      break;
    }
  }
  node_->receive(frame, now_);
  return IoStatus::ok;
}

IoStatus SimCanBus::receive(CanFrame& frame) noexcept {
  if (count_ == 0) return IoStatus::would_block;
  frame = queue_[head_];
  head_ = (head_ + 1) % kQueueCapacity;
  --count_;
  return IoStatus::ok;
}

void SimCanBus::push(const CanFrame& frame) noexcept {
  if (count_ == kQueueCapacity) {
    ++overflows_;  // like a full socket receive buffer: the new frame is lost
    return;
  }
  queue_[(head_ + count_) % kQueueCapacity] = frame;
  ++count_;
}

void SimCanBus::deliver(const CanFrame& frame) noexcept {
  if (!bus_off_) push(frame);
}

void SimCanBus::advance_to(std::chrono::nanoseconds now, PlantPort& plant) noexcept {
  now_ = now;
  node_->advance_to(now, plant, *this);
}

void SimCanBus::set_bus_off(bool bus_off) noexcept {
  if (bus_off == bus_off_) return;
  valve_node::ControllerEvents events;
  if (bus_off) {
    events.bus_off = true;
  } else {
    events.restarted = true;
  }
  bus_off_ = bus_off;
  if (bus_off) {
    publish(CanBusState::bus_off, 256, rx_errors_.get());
  } else {
    publish(CanBusState::error_active, 0, 0);  // restart-ms: the controller starts over
  }
  push(valve_node::error_frame(events));
}

void SimCanBus::set_error_passive(bool passive) noexcept {
  valve_node::ControllerEvents events;
  events.error_passive = passive;
  events.error_active = !passive;
  if (passive) {
    publish(CanBusState::error_passive, 128, rx_errors_.get());
  } else {
    publish(CanBusState::error_active, 0, 0);
  }
  push(valve_node::error_frame(events));
}

void SimCanBus::set_error_counters(std::uint16_t tx_errors, std::uint16_t rx_errors) noexcept {
  tx_errors = std::min<std::uint16_t>(tx_errors, 127);
  rx_errors = std::min<std::uint16_t>(rx_errors, 127);
  const bool warning = tx_errors >= 96 || rx_errors >= 96;
  publish(warning ? CanBusState::error_warning : CanBusState::error_active, tx_errors, rx_errors);
}

void SimCanBus::publish(CanBusState state, std::uint16_t tx_errors, std::uint16_t rx_errors) noexcept {
  state_.set(state);
  tx_errors_.set(tx_errors);
  rx_errors_.set(rx_errors);
}

CanBusDiagnostics SimCanBus::read() noexcept {
  CanBusDiagnostics out;
  out.state = state_.get();
  out.counters_known = true;
  out.tx_errors = tx_errors_.get();
  out.rx_errors = rx_errors_.get();
  out.txqueuelen = txqueuelen_.get();
  return out;
}

bool SimCanBus::last_sent(std::uint32_t id, CanFrame& frame) const noexcept {
  for (std::size_t i = 0; i < kTrackedIds; ++i) {
    if (last_sent_valid_[i] && last_sent_[i].id == id) {
      frame = last_sent_[i];
      return true;
    }
  }
  return false;
}

}  // namespace rispa::drivers::sim
