#pragma once
// CAN_RAW socket on a SocketCAN interface, non-blocking, with id filters and an error-frame mask.
#include <linux/can.h>

#include <span>
#include <string>

#include "drivers/hal/can.hpp"

namespace rispa::drivers::linux_backend {

class LinuxCanSocket final : public CanSocket {
 public:
  // Throws std::system_error naming the interface on failure (non-RT, at start-up).
  LinuxCanSocket(const std::string& interface, std::span<const can_filter> filters,
                 can_err_mask_t error_mask);
  ~LinuxCanSocket() override;
  LinuxCanSocket(const LinuxCanSocket&) = delete;
  LinuxCanSocket& operator=(const LinuxCanSocket&) = delete;
  LinuxCanSocket(LinuxCanSocket&&) = delete;
  LinuxCanSocket& operator=(LinuxCanSocket&&) = delete;

  IoStatus send(const CanFrame& frame) noexcept override;
  IoStatus receive(CanFrame& frame) noexcept override;

 private:
  int fd_ = -1;
};

// True when the interface exists (for tests that skip without vcan0/can0).
[[nodiscard]] bool can_interface_exists(const std::string& interface) noexcept;

}  // namespace rispa::drivers::linux_backend
