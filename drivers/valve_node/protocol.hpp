#pragma once
// CiA 401-style analog-output node: frame encoding and decoding (drivers/README.md, "Valves").
// Pure functions, allocation-free, unit-tested byte by byte.
#include <linux/can.h>
#include <linux/can/error.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "drivers/hal/can.hpp"

namespace rispa::drivers::valve_node {

inline constexpr std::uint32_t kNmtId = 0x000;
inline constexpr std::uint32_t kEmcyBase = 0x080;
inline constexpr std::uint32_t kTpdo1Base = 0x180;
inline constexpr std::uint32_t kRpdo1Base = 0x200;
inline constexpr std::uint32_t kTpdo2Base = 0x280;
inline constexpr std::uint32_t kRpdo2Base = 0x300;
inline constexpr std::uint32_t kHeartbeatBase = 0x700;

inline constexpr std::size_t kChannelsPerPdo = 4;
inline constexpr std::size_t kMaxChannels = 8;  // RPDO1 + RPDO2

enum class NmtCommand : std::uint8_t {
  start = 0x01,
  stop = 0x02,
  enter_pre_operational = 0x80,
  reset_node = 0x81,
  reset_communication = 0x82,
};

enum class NmtState : std::uint8_t {
  boot_up = 0x00,
  stopped = 0x04,
  operational = 0x05,
  pre_operational = 0x7F
};

// 0..full scale kPa <-> 0..65535, rounded to nearest, clamped (NaN -> 0, i.e. vent).
[[nodiscard]] std::uint16_t encode_pressure(double pressure_kpa, double full_scale_kpa) noexcept;
[[nodiscard]] double decode_pressure(std::uint16_t raw, double full_scale_kpa) noexcept;

[[nodiscard]] CanFrame nmt_frame(NmtCommand command, std::uint8_t node_id) noexcept;
// PDO number 0 (RPDO1: channels 1-4) or 1 (RPDO2: channels 5-8), always 8 bytes; raw holds the
// four channel values of that PDO.
[[nodiscard]] CanFrame rpdo_frame(std::size_t pdo, std::uint8_t node_id,
                                  std::span<const std::uint16_t, kChannelsPerPdo> raw) noexcept;
[[nodiscard]] CanFrame tpdo_frame(std::size_t pdo, std::uint8_t node_id,
                                  std::span<const std::uint16_t, kChannelsPerPdo> raw) noexcept;
[[nodiscard]] CanFrame heartbeat_frame(std::uint8_t node_id, NmtState state) noexcept;

struct Emcy {
  std::uint16_t error_code = 0;  // 0x0000 = error reset / no error
  std::uint8_t error_register = 0;
  std::array<std::uint8_t, 5> vendor{};
};
[[nodiscard]] CanFrame emcy_frame(std::uint8_t node_id, const Emcy& emcy) noexcept;

// What a received frame is, relative to one node.
enum class FrameKind : std::uint8_t { nmt, rpdo1, rpdo2, tpdo1, tpdo2, heartbeat, emcy, error, other };
[[nodiscard]] FrameKind classify(const CanFrame& frame, std::uint8_t node_id) noexcept;

// Decoders return nullopt for a frame of the wrong length.
[[nodiscard]] std::optional<std::array<std::uint16_t, kChannelsPerPdo>> decode_pdo(
    const CanFrame& frame) noexcept;
[[nodiscard]] std::optional<NmtState> decode_heartbeat(const CanFrame& frame) noexcept;
[[nodiscard]] std::optional<Emcy> decode_emcy(const CanFrame& frame) noexcept;
struct NmtRequest {
  NmtCommand command;
  std::uint8_t node_id;  // 0 = all nodes
};
[[nodiscard]] std::optional<NmtRequest> decode_nmt(const CanFrame& frame) noexcept;

// SocketCAN error frames (linux/can/error.h).
struct ControllerEvents {
  bool bus_off = false;        // CAN_ERR_BUSOFF
  bool restarted = false;      // CAN_ERR_RESTARTED (after restart-ms)
  bool error_passive = false;  // CAN_ERR_CRTL with RX/TX passive
  bool error_active = false;   // CAN_ERR_CRTL_ACTIVE: back to error active
  bool warning = false;        // CAN_ERR_CRTL RX/TX warning
  bool overflow = false;       // CAN_ERR_CRTL RX/TX buffer overflow
  bool tx_timeout = false;     // CAN_ERR_TX_TIMEOUT
};
[[nodiscard]] ControllerEvents decode_error_frame(const CanFrame& frame) noexcept;
[[nodiscard]] CanFrame error_frame(const ControllerEvents& events) noexcept;  // for the simulated bus

// Error classes the driver subscribes to with CAN_RAW_ERR_FILTER.
inline constexpr can_err_mask_t kErrorMask =
    CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_BUSOFF | CAN_ERR_RESTARTED;
// CAN_RAW_FILTER entries: the node's TPDO1, TPDO2, heartbeat and EMCY, exact 11-bit matches.
inline constexpr std::size_t kReceiveFilterCount = 4;
[[nodiscard]] std::array<can_filter, kReceiveFilterCount> receive_filters(std::uint8_t node_id) noexcept;

}  // namespace rispa::drivers::valve_node
