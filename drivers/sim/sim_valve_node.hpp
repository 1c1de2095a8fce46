#pragma once
// The CiA 401-style analog-output node as the valve driver sees it on the bus: NMT states
// (boot-up -> pre-operational, start / stop / reset), a heartbeat every 100 ms, RPDO set-points
// applied to the plant's regulators, outputs vented when no RPDO arrives for 100 ms or the
// regulators are unpowered (valve_enable low), TPDO feedback of the plant's outlet pressures.
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>

#include "drivers/hal/can.hpp"
#include "drivers/sim/plant_port.hpp"
#include "drivers/valve_node/protocol.hpp"

namespace rispa::drivers::sim {

struct ValveNodeSimConfig {
  std::uint8_t node_id = 0x10;
  std::size_t channel_count = 5;
  double full_scale_kpa = 100.0;
  std::chrono::nanoseconds heartbeat_period = std::chrono::milliseconds(100);
  std::chrono::nanoseconds rpdo_timeout = std::chrono::milliseconds(100);
  std::chrono::nanoseconds tpdo_period = std::chrono::milliseconds(20);
};

class SimCanBus;

class SimValveNode {
 public:
  explicit SimValveNode(ValveNodeSimConfig config) noexcept : config_(config) {}

  // A frame the firmware sent, seen by the node at the bus's current time.
  void receive(const CanFrame& frame, std::chrono::nanoseconds now) noexcept;
  // Applies outputs to the plant and queues heartbeat / TPDO frames on the bus.
  void advance_to(std::chrono::nanoseconds now, PlantPort& plant, SimCanBus& bus) noexcept;

  void set_regulators_powered(bool powered) noexcept { powered_ = powered; }

  // Faults.
  void set_heartbeat_lost(bool lost) noexcept { heartbeat_lost_ = lost; }
  void set_stuck_open(std::size_t channel, bool stuck) noexcept;
  // Queues an EMCY (error code 0 = error reset) for the next advance.
  void raise_emcy(std::uint16_t error_code, std::uint8_t error_register) noexcept;
  // A node reset: boot-up message, then pre-operational until NMT start.
  void reset() noexcept;

  [[nodiscard]] valve_node::NmtState state() const noexcept { return state_; }
  [[nodiscard]] double output_kpa(std::size_t channel) const noexcept { return outputs_kpa_[channel]; }
  [[nodiscard]] std::uint16_t setpoint_raw(std::size_t channel) const noexcept { return setpoints_[channel]; }
  [[nodiscard]] std::uint64_t rpdos_received() const noexcept { return rpdos_; }
  [[nodiscard]] std::uint64_t rpdo_timeouts() const noexcept { return rpdo_timeouts_; }
  [[nodiscard]] const ValveNodeSimConfig& config() const noexcept { return config_; }

 private:
  ValveNodeSimConfig config_;
  valve_node::NmtState state_ = valve_node::NmtState::pre_operational;
  bool boot_message_pending_ = true;
  bool powered_ = true;
  bool heartbeat_lost_ = false;
  bool vented_by_timeout_ = false;
  std::array<bool, valve_node::kMaxChannels> stuck_open_{};
  std::array<std::uint16_t, valve_node::kMaxChannels> setpoints_{};
  std::array<double, valve_node::kMaxChannels> outputs_kpa_{};
  bool rpdo_seen_ = false;
  std::chrono::nanoseconds last_rpdo_{0};
  bool timers_started_ = false;
  std::chrono::nanoseconds next_heartbeat_{0};
  std::chrono::nanoseconds next_tpdo_{0};
  bool emcy_pending_ = false;
  valve_node::Emcy emcy_{};
  std::uint64_t rpdos_ = 0;
  std::uint64_t rpdo_timeouts_ = 0;
};

}  // namespace rispa::drivers::sim
