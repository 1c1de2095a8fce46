#pragma once
// CAN transport: a non-blocking frame socket. Frames use the SocketCAN can_id encoding
// (CAN_EFF_FLAG / CAN_RTR_FLAG / CAN_ERR_FLAG in the top bits, linux/can.h) so that error frames
// from the kernel and from the simulated bus look the same to the driver.
#include <array>
#include <cstdint>
#include <string_view>

#include "drivers/hal/status.hpp"

namespace rispa::drivers {

struct CanFrame {
  std::uint32_t id = 0;  // 11-bit identifier, or CAN_ERR_FLAG | error class bits
  std::uint8_t length = 0;
  std::array<std::uint8_t, 8> data{};
};

class CanSocket {
 public:
  virtual ~CanSocket() = default;
  // Never blocks: a full transmit queue gives no_buffer (ENOBUFS) or would_block (EAGAIN).
  virtual IoStatus send(const CanFrame& frame) noexcept = 0;
  // Never blocks: would_block when nothing is queued.
  virtual IoStatus receive(CanFrame& frame) noexcept = 0;
};

// The CAN controller's fault confinement state (ISO 11898-1; linux/can/netlink.h enum can_state).
enum class CanBusState : std::uint8_t {
  unknown,        // the interface reports no state (vcan, or the query failed)
  error_active,   // both error counters below 96
  error_warning,  // a counter at 96 or above
  error_passive,  // a counter at 128 or above
  bus_off,        // the transmit counter passed 255: the controller has left the bus
  stopped,        // the interface is down
  sleeping,
};

[[nodiscard]] std::string_view to_string(CanBusState state) noexcept;

// What the kernel reports about the controller and its interface, at one reading.
struct CanBusDiagnostics {
  CanBusState state = CanBusState::unknown;
  bool counters_known = false;   // the driver reports its error counters (not every driver does)
  std::uint16_t tx_errors = 0;   // transmit error counter (TEC)
  std::uint16_t rx_errors = 0;   // receive error counter (REC)
  std::int32_t txqueuelen = -1;  // the interface's transmit queue length in frames; -1: unknown
};

// Reads the diagnostics: netlink and ioctl on the board, the simulated bus's state in simulation.
// Not for the control thread (system calls); safe to call from one other thread while the control
// thread uses the CanSocket.
class CanBusMonitor {
 public:
  virtual ~CanBusMonitor() = default;
  [[nodiscard]] virtual CanBusDiagnostics read() noexcept = 0;
};

}  // namespace rispa::drivers
