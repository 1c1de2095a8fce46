#include "drivers/sim/sim_valve_node.hpp"

#include "drivers/sim/sim_can_bus.hpp"

namespace rispa::drivers::sim {

namespace vn = valve_node;

void SimValveNode::set_stuck_open(std::size_t channel, bool stuck) noexcept {
  if (channel < stuck_open_.size()) stuck_open_[channel] = stuck;
}

void SimValveNode::raise_emcy(std::uint16_t error_code, std::uint8_t error_register) noexcept {
  emcy_ = {error_code, error_register, {}};
  emcy_pending_ = true;
}

void SimValveNode::reset() noexcept {
  state_ = vn::NmtState::pre_operational;
  boot_message_pending_ = true;
  setpoints_.fill(0);
  rpdo_seen_ = false;
}

void SimValveNode::receive(const CanFrame& frame, std::chrono::nanoseconds now) noexcept {
  switch (vn::classify(frame, config_.node_id)) {
    case vn::FrameKind::nmt:
      if (const auto nmt = vn::decode_nmt(frame);
          nmt && (nmt->node_id == 0 || nmt->node_id == config_.node_id)) {
        switch (nmt->command) {
          case vn::NmtCommand::start:
            state_ = vn::NmtState::operational;
            break;
          case vn::NmtCommand::stop:
            state_ = vn::NmtState::stopped;
            break;
          case vn::NmtCommand::enter_pre_operational:
            state_ = vn::NmtState::pre_operational;
            break;
          case vn::NmtCommand::reset_node:
          case vn::NmtCommand::reset_communication:
            reset();
            break;
        }
      }
      break;
    case vn::FrameKind::rpdo1:
    case vn::FrameKind::rpdo2: {
      // PDOs are processed only in the operational state (CiA 301).
      const auto raw = vn::decode_pdo(frame);
      if (state_ != vn::NmtState::operational || !raw) break;
      const std::size_t first =
          vn::classify(frame, config_.node_id) == vn::FrameKind::rpdo1 ? 0 : vn::kChannelsPerPdo;
      for (std::size_t i = 0; i < vn::kChannelsPerPdo && first + i < config_.channel_count; ++i) {
        setpoints_[first + i] = (*raw)[i];
      }
      rpdo_seen_ = true;
      last_rpdo_ = now;
      ++rpdos_;
      break;
    }
    default:
      break;
  }
}

void SimValveNode::advance_to(std::chrono::nanoseconds now, PlantPort& plant, SimCanBus& bus) noexcept {
  if (!timers_started_) {
    timers_started_ = true;
    next_heartbeat_ = now + config_.heartbeat_period;
    next_tpdo_ = now;
  }
  if (boot_message_pending_) {
    boot_message_pending_ = false;
    if (!heartbeat_lost_) bus.deliver(vn::heartbeat_frame(config_.node_id, vn::NmtState::boot_up));
  }
  if (now >= next_heartbeat_) {
    if (!heartbeat_lost_) bus.deliver(vn::heartbeat_frame(config_.node_id, state_));
    while (next_heartbeat_ <= now) next_heartbeat_ += config_.heartbeat_period;
  }
  if (emcy_pending_) {
    emcy_pending_ = false;
    bus.deliver(vn::emcy_frame(config_.node_id, emcy_));
  }

  const bool operational = state_ == vn::NmtState::operational;
  const bool timed_out = !rpdo_seen_ || now - last_rpdo_ > config_.rpdo_timeout;
  if (operational && rpdo_seen_ && timed_out && !vented_by_timeout_) ++rpdo_timeouts_;
  vented_by_timeout_ = operational && rpdo_seen_ && timed_out;
  const bool drive = operational && !timed_out && powered_;
  for (std::size_t ch = 0; ch < config_.channel_count; ++ch) {
    double out = drive ? vn::decode_pressure(setpoints_[ch], config_.full_scale_kpa) : 0.0;
    if (stuck_open_[ch]) out = config_.full_scale_kpa;  // a regulator stuck open passes full supply
    outputs_kpa_[ch] = out;
    plant.set_pressure_setpoint_kpa(ch, out);
  }

  if (operational && now >= next_tpdo_) {
    std::array<std::uint16_t, vn::kMaxChannels> raw{};
    for (std::size_t ch = 0; ch < config_.channel_count; ++ch) {
      const double measured = stuck_open_[ch] ? config_.full_scale_kpa : plant.outlet_pressure_kpa(ch);
      raw[ch] = vn::encode_pressure(measured, config_.full_scale_kpa);
    }
    const std::size_t pdos = (config_.channel_count + vn::kChannelsPerPdo - 1) / vn::kChannelsPerPdo;
    for (std::size_t pdo = 0; pdo < pdos; ++pdo) {
      bus.deliver(vn::tpdo_frame(pdo, config_.node_id,
                                 std::span<const std::uint16_t, vn::kChannelsPerPdo>(
                                     raw.data() + pdo * vn::kChannelsPerPdo, vn::kChannelsPerPdo)));
    }
    while (next_tpdo_ <= now) next_tpdo_ += config_.tpdo_period;
  }
}

}  // namespace rispa::drivers::sim
