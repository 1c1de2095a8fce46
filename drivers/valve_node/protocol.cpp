#include "drivers/valve_node/protocol.hpp"

#include <cmath>

namespace rispa::drivers::valve_node {

namespace {
constexpr std::uint32_t kStandardIdMask = CAN_SFF_MASK;

CanFrame frame(std::uint32_t id, std::uint8_t length) noexcept {
  CanFrame f;
  f.id = id;
  f.length = length;
  return f;
}

void put_u16(CanFrame& f, std::size_t offset, std::uint16_t value) noexcept {
  f.data[offset] = static_cast<std::uint8_t>(value & 0xFFU);
  f.data[offset + 1] = static_cast<std::uint8_t>(value >> 8);
}

std::uint16_t get_u16(const CanFrame& f, std::size_t offset) noexcept {
  return static_cast<std::uint16_t>(f.data[offset] | (f.data[offset + 1] << 8));
}

CanFrame pdo(std::uint32_t base, std::uint8_t node_id,
             std::span<const std::uint16_t, kChannelsPerPdo> raw) noexcept {
  CanFrame f = frame(base + node_id, 8);
  for (std::size_t i = 0; i < kChannelsPerPdo; ++i) put_u16(f, 2 * i, raw[i]);
  return f;
}
}  // namespace

std::uint16_t encode_pressure(double pressure_kpa, double full_scale_kpa) noexcept {
  if (!(pressure_kpa > 0.0) || !(full_scale_kpa > 0.0)) return 0;  // also NaN: vent
  if (pressure_kpa >= full_scale_kpa) return 0xFFFF;
  return static_cast<std::uint16_t>(std::lround(pressure_kpa / full_scale_kpa * 65535.0));
}

double decode_pressure(std::uint16_t raw, double full_scale_kpa) noexcept {
  return raw * full_scale_kpa / 65535.0;
}

CanFrame nmt_frame(NmtCommand command, std::uint8_t node_id) noexcept {
  CanFrame f = frame(kNmtId, 2);
  f.data[0] = static_cast<std::uint8_t>(command);
  f.data[1] = node_id;
  return f;
}

CanFrame rpdo_frame(std::size_t pdo_index, std::uint8_t node_id,
                    std::span<const std::uint16_t, kChannelsPerPdo> raw) noexcept {
  return pdo(pdo_index == 0 ? kRpdo1Base : kRpdo2Base, node_id, raw);
}

CanFrame tpdo_frame(std::size_t pdo_index, std::uint8_t node_id,
                    std::span<const std::uint16_t, kChannelsPerPdo> raw) noexcept {
  return pdo(pdo_index == 0 ? kTpdo1Base : kTpdo2Base, node_id, raw);
}

CanFrame heartbeat_frame(std::uint8_t node_id, NmtState state) noexcept {
  CanFrame f = frame(kHeartbeatBase + node_id, 1);
  f.data[0] = static_cast<std::uint8_t>(state);
  return f;
}

CanFrame emcy_frame(std::uint8_t node_id, const Emcy& emcy) noexcept {
  CanFrame f = frame(kEmcyBase + node_id, 8);
  put_u16(f, 0, emcy.error_code);
  f.data[2] = emcy.error_register;
  for (std::size_t i = 0; i < emcy.vendor.size(); ++i) f.data[3 + i] = emcy.vendor[i];
  return f;
}

FrameKind classify(const CanFrame& f, std::uint8_t node_id) noexcept {
  if ((f.id & CAN_ERR_FLAG) != 0) return FrameKind::error;
  if ((f.id & (CAN_EFF_FLAG | CAN_RTR_FLAG)) != 0) return FrameKind::other;
  const std::uint32_t id = f.id & kStandardIdMask;
  if (id == kNmtId) return FrameKind::nmt;
  if (id == kEmcyBase + node_id) return FrameKind::emcy;
  if (id == kTpdo1Base + node_id) return FrameKind::tpdo1;
  if (id == kTpdo2Base + node_id) return FrameKind::tpdo2;
  if (id == kRpdo1Base + node_id) return FrameKind::rpdo1;
  if (id == kRpdo2Base + node_id) return FrameKind::rpdo2;
  if (id == kHeartbeatBase + node_id) return FrameKind::heartbeat;
  return FrameKind::other;
}

std::optional<std::array<std::uint16_t, kChannelsPerPdo>> decode_pdo(const CanFrame& f) noexcept {
  if (f.length != 8) return std::nullopt;
  std::array<std::uint16_t, kChannelsPerPdo> raw{};
  for (std::size_t i = 0; i < kChannelsPerPdo; ++i) raw[i] = get_u16(f, 2 * i);
  return raw;
}

std::optional<NmtState> decode_heartbeat(const CanFrame& f) noexcept {
  if (f.length != 1) return std::nullopt;
  // The top bit is the CANopen toggle bit of node guarding; heartbeats send it as 0.
  const auto state = static_cast<std::uint8_t>(f.data[0] & 0x7FU);
  switch (state) {
    case 0x00:
      return NmtState::boot_up;
    case 0x04:
      return NmtState::stopped;
    case 0x05:
      return NmtState::operational;
    case 0x7F:
      return NmtState::pre_operational;
    default:
      return std::nullopt;
  }
}

std::optional<Emcy> decode_emcy(const CanFrame& f) noexcept {
  if (f.length != 8) return std::nullopt;
  Emcy e;
  e.error_code = get_u16(f, 0);
  e.error_register = f.data[2];
  for (std::size_t i = 0; i < e.vendor.size(); ++i) e.vendor[i] = f.data[3 + i];
  return e;
}

std::optional<NmtRequest> decode_nmt(const CanFrame& f) noexcept {
  if (f.length != 2) return std::nullopt;
  switch (f.data[0]) {
    case 0x01:
    case 0x02:
    case 0x80:
    case 0x81:
    case 0x82:
      return NmtRequest{static_cast<NmtCommand>(f.data[0]), f.data[1]};
    default:
      return std::nullopt;
  }
}

ControllerEvents decode_error_frame(const CanFrame& f) noexcept {
  ControllerEvents e;
  if ((f.id & CAN_ERR_FLAG) == 0) return e;
  e.bus_off = (f.id & CAN_ERR_BUSOFF) != 0;
  e.restarted = (f.id & CAN_ERR_RESTARTED) != 0;
  e.tx_timeout = (f.id & CAN_ERR_TX_TIMEOUT) != 0;
  if ((f.id & CAN_ERR_CRTL) != 0 && f.length == CAN_ERR_DLC) {
    const std::uint8_t c = f.data[1];
    e.error_passive = (c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0;
    e.warning = (c & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0;
    e.overflow = (c & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW)) != 0;
    e.error_active = (c & CAN_ERR_CRTL_ACTIVE) != 0;
  }
  return e;
}

CanFrame error_frame(const ControllerEvents& e) noexcept {
  CanFrame f = frame(CAN_ERR_FLAG, CAN_ERR_DLC);
  if (e.bus_off) f.id |= CAN_ERR_BUSOFF;
  if (e.restarted) f.id |= CAN_ERR_RESTARTED;
  if (e.tx_timeout) f.id |= CAN_ERR_TX_TIMEOUT;
  std::uint8_t c = 0;
  if (e.error_passive) c |= CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE;
  if (e.warning) c |= CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING;
  if (e.overflow) c |= CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW;
  if (e.error_active) c |= CAN_ERR_CRTL_ACTIVE;
  if (c != 0) {
    f.id |= CAN_ERR_CRTL;
    f.data[1] = c;
  }
  return f;
}

std::array<can_filter, kReceiveFilterCount> receive_filters(std::uint8_t node_id) noexcept {
  // CAN_EFF_FLAG | CAN_RTR_FLAG in the mask: only standard data frames match.
  constexpr canid_t kMask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
  return {{{kTpdo1Base + node_id, kMask},
           {kTpdo2Base + node_id, kMask},
           {kHeartbeatBase + node_id, kMask},
           {kEmcyBase + node_id, kMask}}};
}

}  // namespace rispa::drivers::valve_node
