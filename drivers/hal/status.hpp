#pragma once
// Status values returned by every hot-path transport call (never exceptions), and the mapping from
// the errno values the Linux interfaces return (kernel Documentation/i2c/fault-codes.rst, socketcan).
#include <cstdint>
#include <string_view>

namespace rispa::drivers {

enum class IoStatus : std::uint8_t {
  ok,
  would_block,       // nothing to receive, or (CAN) EAGAIN on a full non-blocking socket
  no_buffer,         // ENOBUFS: the CAN transmit queue is full
  address_nack,      // ENXIO: no device acknowledged its address (absent or disconnected)
  data_nack,         // EREMOTEIO / EIO: the device stopped acknowledging during the transfer
  arbitration_lost,  // I2C EAGAIN: another master won the bus
  timeout,           // ETIMEDOUT: a stuck bus (SDA held low) or clock stretching too long
  network_down,      // ENETDOWN / ENXIO on a socket: the CAN interface is down
  no_device,         // ENODEV / ENOENT: the device file or interface went away
  unsupported,       // EOPNOTSUPP: the adapter lacks the SMBus transfer
  invalid,           // EINVAL / EBADF: a programming or configuration error
  mismatch,          // the transfers succeeded but a read-back differs from what was written
  other,
};

[[nodiscard]] std::string_view to_string(IoStatus status) noexcept;

// I2C adapters report address NACKs as ENXIO and EAGAIN as lost arbitration.
[[nodiscard]] IoStatus i2c_status_from_errno(int error_number) noexcept;
// Sockets report EAGAIN for "would block" and ENOBUFS for a full transmit queue.
[[nodiscard]] IoStatus socket_status_from_errno(int error_number) noexcept;

// A value plus the status of the transfer that produced it; value is meaningful only when ok.
template <typename T>
struct IoResult {
  IoStatus status = IoStatus::ok;
  T value{};
  [[nodiscard]] bool ok() const noexcept { return status == IoStatus::ok; }
};

}  // namespace rispa::drivers
