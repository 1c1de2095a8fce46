#pragma once
// The CAN controller's state and error counters and the interface's transmit queue length, from the kernel's
// rtnetlink interface: one RTM_GETLINK request per read() for the interface, whose reply carries
// IFLA_TXQLEN and, for a CAN device, IFLA_LINKINFO / IFLA_INFO_DATA with IFLA_CAN_STATE and (where the driver
// implements it) IFLA_CAN_BERR_COUNTER. Each read() opens and closes its own netlink socket: for the
// supervising thread, never the control thread.
#include <cstddef>
#include <span>
#include <string>

#include "drivers/hal/can.hpp"

namespace rispa::drivers::linux_backend {

class LinuxCanMonitor final : public CanBusMonitor {
 public:
  explicit LinuxCanMonitor(std::string interface) : interface_(std::move(interface)) {}
  // Every field the kernel does not report stays unknown (vcan has no CAN state; the interface may be gone).
  [[nodiscard]] CanBusDiagnostics read() noexcept override;

 private:
  std::string interface_;
};

// The diagnostics in one RTM_NEWLINK reply (its netlink messages as received); pure, for tests.
[[nodiscard]] CanBusDiagnostics parse_link_reply(std::span<const unsigned char> reply) noexcept;
// The kernel's enum can_state as a CanBusState (unknown for values the kernel may add).
[[nodiscard]] CanBusState can_bus_state_from_kernel(std::uint32_t state) noexcept;

}  // namespace rispa::drivers::linux_backend
