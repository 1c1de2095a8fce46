#pragma once
// A simulated CAN bus between the firmware's socket and the valve node, with controller-level
// fault injection. Implements the CanSocket transport, and the CanBusMonitor the daemon's supervising
// thread reads: the controller's state and error counters follow the injected faults (error-passive at
// TEC 128, bus-off at 256, set_error_counters for the climb before them), published for that thread. Frames
// the node sends are queued for the firmware (bounded, allocation-free after construction); frames the
// firmware sends reach the node at once.
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>

#include "drivers/hal/can.hpp"
#include "drivers/hal/counter.hpp"
#include "drivers/sim/sim_valve_node.hpp"

namespace rispa::drivers::sim {

class SimCanBus final : public CanSocket, public CanBusMonitor {
 public:
  static constexpr std::size_t kQueueCapacity = 64;
  // Linux's default transmit queue length for CAN interfaces (drivers/net/can/dev: 10 frames).
  static constexpr std::int32_t kDefaultTxQueueLen = 10;

  explicit SimCanBus(SimValveNode& node) noexcept : node_(&node) {
    publish(CanBusState::error_active, 0, 0);
    txqueuelen_.set(kDefaultTxQueueLen);
  }

  IoStatus send(const CanFrame& frame) noexcept override;
  IoStatus receive(CanFrame& frame) noexcept override;

  void advance_to(std::chrono::nanoseconds now, PlantPort& plant) noexcept;
  // The node's side: queue a frame for the firmware (dropped while bus-off; counted on overflow).
  void deliver(const CanFrame& frame) noexcept;

  // Faults. Bus-off: an error frame, then every send fails with ENOBUFS and nothing is received
  // until cleared, which sends a "restarted" error frame (as restart-ms does).
  void set_bus_off(bool bus_off) noexcept;
  void set_error_passive(bool passive) noexcept;
  // The next `count` sends fail with ENOBUFS.
  void inject_enobufs(std::uint32_t count) noexcept { enobufs_next_ += count; }
  // Error counters of a controller still error-active or error-warning (each below 128), as a noisy bus
  // drives them; the state follows them (warning from 96). Cleared by set_bus_off(false).
  void set_error_counters(std::uint16_t tx_errors, std::uint16_t rx_errors) noexcept;
  void set_txqueuelen(std::int32_t frames) noexcept { txqueuelen_.set(frames); }

  // Any thread: the controller as the kernel would report it.
  [[nodiscard]] CanBusDiagnostics read() noexcept override;

  [[nodiscard]] std::uint64_t frames_sent() const noexcept { return sent_; }
  [[nodiscard]] std::uint64_t queue_overflows() const noexcept { return overflows_; }
  // The last frame the firmware sent with this id (for byte-level checks); false if none.
  [[nodiscard]] bool last_sent(std::uint32_t id, CanFrame& frame) const noexcept;

 private:
  void push(const CanFrame& frame) noexcept;
  void publish(CanBusState state, std::uint16_t tx_errors, std::uint16_t rx_errors) noexcept;

  SimValveNode* node_;
  std::chrono::nanoseconds now_{0};
  std::array<CanFrame, kQueueCapacity> queue_{};
  std::size_t head_ = 0;
  std::size_t count_ = 0;
  bool bus_off_ = false;
  std::uint32_t enobufs_next_ = 0;
  std::uint64_t sent_ = 0;
  std::uint64_t overflows_ = 0;
  Published<CanBusState> state_;
  Published<std::uint16_t> tx_errors_;
  Published<std::uint16_t> rx_errors_;
  Published<std::int32_t> txqueuelen_;
  static constexpr std::size_t kTrackedIds = 8;
  std::array<CanFrame, kTrackedIds> last_sent_{};
  std::array<bool, kTrackedIds> last_sent_valid_{};
};

}  // namespace rispa::drivers::sim
