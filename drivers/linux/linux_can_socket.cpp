#include "drivers/linux/linux_can_socket.hpp"

#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

namespace rispa::drivers::linux_backend {

bool can_interface_exists(const std::string& interface) noexcept {
  return ::if_nametoindex(interface.c_str()) != 0;
}

LinuxCanSocket::LinuxCanSocket(const std::string& interface, std::span<const can_filter> filters,
                               can_err_mask_t error_mask) {
  const unsigned index = ::if_nametoindex(interface.c_str());
  if (index == 0) throw std::system_error(errno, std::generic_category(), "CAN interface " + interface);
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) throw std::system_error(errno, std::generic_category(), "CAN_RAW socket for " + interface);
  auto fail = [&](const char* what) {
    const int error = errno;
    ::close(fd_);
    fd_ = -1;
    throw std::system_error(error, std::generic_category(), std::string(what) + " on " + interface);
  };
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
                   static_cast<socklen_t>(filters.size_bytes())) < 0) {
    fail("CAN_RAW_FILTER");
  }
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &error_mask, sizeof error_mask) < 0)
    fail("CAN_RAW_ERR_FILTER");
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = static_cast<int>(index);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address) < 0) fail("bind");
}

LinuxCanSocket::~LinuxCanSocket() {
  if (fd_ >= 0) ::close(fd_);
}

IoStatus LinuxCanSocket::send(const CanFrame& frame) noexcept {
  can_frame raw{};
  raw.can_id = frame.id;
  raw.len = frame.length;
  std::memcpy(raw.data, frame.data.data(), frame.data.size());
  const ssize_t n = ::write(fd_, &raw, sizeof raw);
  if (n == static_cast<ssize_t>(sizeof raw)) return IoStatus::ok;
  return n < 0 ? socket_status_from_errno(errno) : IoStatus::other;
}

IoStatus LinuxCanSocket::receive(CanFrame& frame) noexcept {
  can_frame raw{};
  const ssize_t n = ::read(fd_, &raw, sizeof raw);
  if (n != static_cast<ssize_t>(sizeof raw)) return n < 0 ? socket_status_from_errno(errno) : IoStatus::other;
  frame.id = raw.can_id;
  frame.length = raw.len > 8 ? std::uint8_t{8} : raw.len;
  std::memcpy(frame.data.data(), raw.data, frame.data.size());
  return IoStatus::ok;
}

}  // namespace rispa::drivers::linux_backend
