#pragma once
// CAN transport: a non-blocking frame socket. Frames use the SocketCAN can_id encoding
// (CAN_EFF_FLAG / CAN_RTR_FLAG / CAN_ERR_FLAG in the top bits, linux/can.h) so that error frames
// from the kernel and from the simulated bus look the same to the driver.
#include <array>
#include <cstdint>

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

}  // namespace rispa::drivers
