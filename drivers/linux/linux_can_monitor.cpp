#include "drivers/linux/linux_can_monitor.hpp"

#include <linux/can/netlink.h>
#include <linux/if_link.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cstring>

namespace rispa::drivers::linux_backend {

CanBusState can_bus_state_from_kernel(std::uint32_t state) noexcept {
  switch (state) {
    case CAN_STATE_ERROR_ACTIVE:
      return CanBusState::error_active;
    case CAN_STATE_ERROR_WARNING:
      return CanBusState::error_warning;
    case CAN_STATE_ERROR_PASSIVE:
      return CanBusState::error_passive;
    case CAN_STATE_BUS_OFF:
      return CanBusState::bus_off;
    case CAN_STATE_STOPPED:
      return CanBusState::stopped;
    case CAN_STATE_SLEEPING:
      return CanBusState::sleeping;
    default:
      return CanBusState::unknown;
  }
}

namespace {

// Netlink's 4-byte alignment (NLMSG_ALIGN, RTA_ALIGN), without the macros' C casts.
constexpr std::size_t aligned(std::size_t n) noexcept { return (n + 3) & ~std::size_t{3}; }

// Calls visit(type, payload) for each attribute in `attributes`, the nesting and byte-order flags masked off.
template <typename Visit>
void for_each_attribute(std::span<const unsigned char> attributes, Visit visit) noexcept {
  while (attributes.size() >= sizeof(rtattr)) {
    rtattr header{};
    std::memcpy(&header, attributes.data(), sizeof header);
    if (header.rta_len < sizeof(rtattr) || header.rta_len > attributes.size()) return;
    visit(static_cast<unsigned>(header.rta_type & NLA_TYPE_MASK),
          attributes.subspan(aligned(sizeof(rtattr)), header.rta_len - aligned(sizeof(rtattr))));
    attributes = attributes.subspan(std::min(aligned(header.rta_len), attributes.size()));
  }
}

template <typename T>
bool read_value(std::span<const unsigned char> payload, T& value) noexcept {
  if (payload.size() < sizeof(T)) return false;
  std::memcpy(&value, payload.data(), sizeof(T));
  return true;
}

void parse_can_data(std::span<const unsigned char> data, CanBusDiagnostics& out) noexcept {
  for_each_attribute(data, [&out](unsigned type, std::span<const unsigned char> payload) {
    std::uint32_t state = 0;
    can_berr_counter counters{};
    if (type == IFLA_CAN_STATE && read_value(payload, state)) out.state = can_bus_state_from_kernel(state);
    if (type == IFLA_CAN_BERR_COUNTER && read_value(payload, counters)) {
      out.counters_known = true;
      out.tx_errors = counters.txerr;
      out.rx_errors = counters.rxerr;
    }
  });
}

}  // namespace

CanBusDiagnostics parse_link_reply(std::span<const unsigned char> reply) noexcept {
  CanBusDiagnostics out;
  while (reply.size() >= sizeof(nlmsghdr)) {
    nlmsghdr message{};
    std::memcpy(&message, reply.data(), sizeof message);
    if (message.nlmsg_len < sizeof(nlmsghdr) || message.nlmsg_len > reply.size()) break;
    const std::span<const unsigned char> body =
        reply.subspan(aligned(sizeof(nlmsghdr)), message.nlmsg_len - aligned(sizeof(nlmsghdr)));
    if (message.nlmsg_type == RTM_NEWLINK && body.size() >= aligned(sizeof(ifinfomsg))) {
      for_each_attribute(body.subspan(aligned(sizeof(ifinfomsg))),
                         [&out](unsigned type, std::span<const unsigned char> payload) {
                           std::uint32_t length = 0;
                           if (type == IFLA_TXQLEN && read_value(payload, length))
                             out.txqueuelen = static_cast<std::int32_t>(length);
                           if (type == IFLA_LINKINFO) {
                             for_each_attribute(payload,
                                                [&out](unsigned info, std::span<const unsigned char> data) {
                                                  if (info == IFLA_INFO_DATA) parse_can_data(data, out);
                                                });
                           }
                         });
    }
    reply = reply.subspan(std::min(aligned(message.nlmsg_len), reply.size()));
  }
  return out;
}

CanBusDiagnostics LinuxCanMonitor::read() noexcept {
  const unsigned index = ::if_nametoindex(interface_.c_str());
  if (index == 0) return {};
  const int fd = ::socket(AF_NETLINK, SOCK_RAW | SOCK_CLOEXEC, NETLINK_ROUTE);
  if (fd < 0) return {};
  // The kernel answers at once; the timeout only bounds a reply that never comes.
  const timeval timeout{0, 200'000};
  (void)::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  struct {
    nlmsghdr header;
    ifinfomsg info;
  } request{};
  request.header.nlmsg_len = sizeof request;
  request.header.nlmsg_type = RTM_GETLINK;
  request.header.nlmsg_flags = NLM_F_REQUEST;
  request.info.ifi_family = AF_UNSPEC;
  request.info.ifi_index = static_cast<int>(index);
  CanBusDiagnostics out;
  alignas(nlmsghdr) std::array<unsigned char, 16384> reply{};  // a link message is about 1.5 KiB
  if (::send(fd, &request, sizeof request, 0) == static_cast<ssize_t>(sizeof request)) {
    const ssize_t n = ::recv(fd, reply.data(), reply.size(), 0);
    if (n > 0)
      out = parse_link_reply(std::span<const unsigned char>(reply.data(), static_cast<std::size_t>(n)));
  }
  ::close(fd);
  return out;
}

}  // namespace rispa::drivers::linux_backend
