#pragma once
// Driver for the CAN valve node over a CanSocket (SocketCAN on the board, sim::SimCanBus in
// simulation). poll() drains every received frame; write_setpoints() sends RPDO1 (+ RPDO2) without
// blocking. The node is (re)started with NMT start whenever its heartbeat shows it is not
// operational (boot-up after a reset, pre-operational), so a rebooted node recovers by itself.
#include <array>
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "drivers/hal/can.hpp"
#include "drivers/hal/counter.hpp"
#include "drivers/hal/health.hpp"
#include "drivers/hal/pressure_output_array.hpp"
#include "drivers/valve_node/config.hpp"
#include "drivers/valve_node/protocol.hpp"

namespace rispa::drivers::valve_node {

class ValveNode final : public PressureOutputArray {
 public:
  // Throws std::invalid_argument with validate()'s message.
  ValveNode(ValveNodeConfig config, CanSocket& socket);

  // Sends NMT start; the heartbeat timeout counts from now. Call before the first poll().
  IoStatus start(std::chrono::nanoseconds now) noexcept;
  // Sends NMT stop (the node vents). Part of the shutdown path after venting set-points.
  IoStatus stop() noexcept;

  [[nodiscard]] std::size_t channel_count() const noexcept override { return config_.channel_count; }
  LinkStatus poll(std::chrono::nanoseconds now) noexcept override;
  WriteStatus write_setpoints(std::span<const double> pressure_kpa,
                              std::chrono::nanoseconds now) noexcept override;
  [[nodiscard]] PressureFeedback feedback(std::size_t channel) const noexcept override;
  [[nodiscard]] LinkStatus link_status() const noexcept override { return link_status_; }
  [[nodiscard]] std::string status() const override;

  [[nodiscard]] std::uint16_t last_emcy_code() const noexcept { return last_emcy_code_.get(); }
  [[nodiscard]] std::uint64_t missed_actuations() const noexcept { return missed_actuations_.get(); }
  [[nodiscard]] std::uint64_t late_writes() const noexcept { return late_writes_.get(); }
  // Frames (set-points and NMT) the kernel refused with ENOBUFS: its transmit queue was full.
  [[nodiscard]] std::uint64_t tx_enobufs() const noexcept { return tx_enobufs_.get(); }

 private:
  IoStatus send(const CanFrame& frame) noexcept;  // counts ENOBUFS
  void handle(const CanFrame& frame, std::chrono::nanoseconds now) noexcept;
  void store_feedback(std::size_t pdo, const std::array<std::uint16_t, kChannelsPerPdo>& raw,
                      std::chrono::nanoseconds now) noexcept;
  [[nodiscard]] LinkStatus current_fault(std::chrono::nanoseconds now) const noexcept;
  void update_channels(std::chrono::nanoseconds now) noexcept;

  const ValveNodeConfig config_;
  CanSocket* socket_;

  // Link state.
  bool started_ = false;
  bool heartbeat_seen_ = false;
  std::chrono::nanoseconds start_time_{0};
  std::chrono::nanoseconds last_heartbeat_{0};
  NmtState node_state_ = NmtState::boot_up;
  bool bus_off_ = false;
  bool error_passive_ = false;
  bool emergency_ = false;
  bool missed_last_write_ = false;
  bool io_error_last_write_ = false;
  HealthFilter health_;
  LinkStatus link_status_ = LinkStatus::not_started;

  // Channels.
  struct Channel {
    double measured_kpa = 0.0;
    bool feedback_seen = false;
    std::chrono::nanoseconds feedback_time{0};
    ChannelStatus status = ChannelStatus::no_feedback;
  };
  std::array<Channel, kMaxChannels> channels_{};
  // Last stuck_open_window_periods set-points per channel (ring), sized at construction.
  std::vector<std::array<double, kMaxChannels>> setpoint_history_;
  std::size_t history_next_ = 0;
  std::size_t history_filled_ = 0;
  bool written_ = false;
  std::chrono::nanoseconds last_write_{0};

  // Counters for the status dump, in its order: the traffic and the writes that failed; the node's
  // heartbeat and NMT; the errors the node and the bus report, and the writes that came late.
  Counter polls_, frames_received_, rpdos_sent_, missed_actuations_, write_errors_, tx_enobufs_;
  Counter heartbeats_, heartbeat_timeouts_, nmt_starts_;
  Counter emcys_, bus_offs_, error_passives_, error_frames_, stuck_open_events_, late_writes_;
  Published<LinkStatus> published_status_;
  Published<std::uint16_t> last_emcy_code_;
};

}  // namespace rispa::drivers::valve_node
