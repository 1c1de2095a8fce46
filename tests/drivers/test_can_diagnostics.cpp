// CAN bus diagnostics: the rtnetlink reply parser on hand-built replies, the Linux monitor against this
// machine's kernel (the loopback interface: a link without CAN data), the error-counter warning rule, and the
// simulated bus's state and counters with the valve node driver's ENOBUFS count.
#include <linux/can/netlink.h>
#include <linux/if_link.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>

#include <catch2/catch.hpp>
#include <cstring>
#include <fstream>
#include <vector>

#include "../support/skip.hpp"
#include "drivers/hal/can_error_watch.hpp"
#include "drivers/linux/linux_can_monitor.hpp"
#include "rig.hpp"

using namespace rispa::drivers;
using namespace rispa::drivers::testing;

namespace {

// Builds netlink messages attribute by attribute (4-byte aligned, as the kernel writes them).
class Message {
 public:
  explicit Message(std::uint16_t type) {
    nlmsghdr header{};
    header.nlmsg_type = type;
    append(&header, sizeof header);
    ifinfomsg info{};
    append(&info, sizeof info);
  }
  template <typename T>
  void attribute(std::uint16_t type, const T& value) {
    attribute(type, &value, sizeof value);
  }
  void attribute(std::uint16_t type, const void* data, std::size_t size) {
    const rtattr header{static_cast<std::uint16_t>(sizeof(rtattr) + size), type};
    append(&header, sizeof header);
    append(data, size);
  }
  std::size_t open(std::uint16_t type) {
    const std::size_t at = bytes_.size();
    attribute(static_cast<std::uint16_t>(type | NLA_F_NESTED), nullptr, 0);
    return at;
  }
  void close(std::size_t at) {
    const auto length = static_cast<std::uint16_t>(bytes_.size() - at);
    std::memcpy(bytes_.data() + at, &length, sizeof length);
  }
  std::vector<unsigned char> done() {
    const auto length = static_cast<std::uint32_t>(bytes_.size());
    std::memcpy(bytes_.data(), &length, sizeof length);
    return bytes_;
  }

 private:
  void append(const void* data, std::size_t size) {
    const auto* p = static_cast<const unsigned char*>(data);
    bytes_.insert(bytes_.end(), p, p + size);
    bytes_.resize((bytes_.size() + 3) & ~std::size_t{3}, 0);
  }
  std::vector<unsigned char> bytes_;
};

std::vector<unsigned char> can_link_reply(std::uint32_t state, bool with_counters) {
  Message m(RTM_NEWLINK);
  m.attribute(IFLA_TXQLEN, std::uint32_t{10});
  const std::size_t linkinfo = m.open(IFLA_LINKINFO);
  m.attribute(IFLA_INFO_KIND, "can", 4);
  const std::size_t data = m.open(IFLA_INFO_DATA);
  m.attribute(IFLA_CAN_RESTART_MS, std::uint32_t{100});
  m.attribute(IFLA_CAN_STATE, state);
  if (with_counters) m.attribute(IFLA_CAN_BERR_COUNTER, can_berr_counter{101, 7});
  m.close(data);
  m.close(linkinfo);
  return m.done();
}

int sysfs_txqueuelen(const char* interface) {
  std::ifstream in(std::string("/sys/class/net/") + interface + "/tx_queue_len");
  int value = -1;
  in >> value;
  return in ? value : -1;
}

}  // namespace

TEST_CASE("rtnetlink: a CAN link's state, error counters and txqueuelen are read from its reply") {
  const auto reply = can_link_reply(CAN_STATE_ERROR_WARNING, true);
  const CanBusDiagnostics d = linux_backend::parse_link_reply(reply);
  CHECK(d.state == CanBusState::error_warning);
  CHECK(d.counters_known);
  CHECK(d.tx_errors == 101);
  CHECK(d.rx_errors == 7);
  CHECK(d.txqueuelen == 10);
  CHECK(to_string(d.state) == "error_warning");
}

TEST_CASE("rtnetlink: a driver without error counters, a link without CAN data and broken replies") {
  // mcp251x reports its state but not its counters.
  CanBusDiagnostics d = linux_backend::parse_link_reply(can_link_reply(CAN_STATE_BUS_OFF, false));
  CHECK(d.state == CanBusState::bus_off);
  CHECK_FALSE(d.counters_known);
  // vcan or loopback: only the queue length.
  Message plain(RTM_NEWLINK);
  plain.attribute(IFLA_TXQLEN, std::uint32_t{3});
  d = linux_backend::parse_link_reply(plain.done());
  CHECK(d.state == CanBusState::unknown);
  CHECK_FALSE(d.counters_known);
  CHECK(d.txqueuelen == 3);
  // Every truncation of a full reply parses without reading past its end, and never invents a state.
  const auto full = can_link_reply(CAN_STATE_ERROR_PASSIVE, true);
  for (std::size_t n = 0; n < full.size(); ++n) {
    std::vector<unsigned char> cut(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n));
    const CanBusDiagnostics partial = linux_backend::parse_link_reply(cut);
    CHECK((partial.state == CanBusState::unknown || partial.state == CanBusState::error_passive));
  }
  // An error message (NLMSG_ERROR) carries no link.
  Message error(NLMSG_ERROR);
  CHECK(linux_backend::parse_link_reply(error.done()).txqueuelen == -1);
  CHECK(linux_backend::can_bus_state_from_kernel(99) == CanBusState::unknown);
}

TEST_CASE("rtnetlink: this machine's kernel answers for the loopback interface and not for a missing one") {
  const int expected = sysfs_txqueuelen("lo");
  if (expected < 0) rispa::testing::skip_test("no /sys/class/net/lo/tx_queue_len on this machine");
  const CanBusDiagnostics lo = linux_backend::LinuxCanMonitor("lo").read();
  CHECK(lo.txqueuelen == expected);
  CHECK(lo.state == CanBusState::unknown);  // not a CAN device
  CHECK_FALSE(lo.counters_known);
  const CanBusDiagnostics missing = linux_backend::LinuxCanMonitor("nocan7").read();
  CHECK(missing.txqueuelen == -1);
  CHECK(missing.state == CanBusState::unknown);
}

TEST_CASE(
    "error-counter warning: once when the counters climb before error-passive, then at most every 10 s") {
  CanErrorWatch watch(10.0);
  CanBusDiagnostics d;
  d.state = CanBusState::error_active;
  CHECK_FALSE(watch.update(d, 0.0));  // counters unknown: nothing to say
  d.counters_known = true;
  CHECK_FALSE(watch.update(d, 1.0));  // 0/0
  d.tx_errors = 8;
  CHECK(watch.update(d, 2.0));  // one error frame
  d.tx_errors = 16;
  CHECK_FALSE(watch.update(d, 3.0));   // still climbing, but within 10 s
  CHECK_FALSE(watch.update(d, 20.0));  // not climbing any more
  d.state = CanBusState::error_warning;
  d.rx_errors = 100;
  CHECK(watch.update(d, 21.0));  // climbing again, 19 s later
  d.state = CanBusState::error_passive;
  d.tx_errors = 130;
  CHECK_FALSE(watch.update(d, 40.0));  // passive: the link fault says it from here
  d.state = CanBusState::error_active;
  d.tx_errors = d.rx_errors = 0;
  CHECK_FALSE(watch.update(d, 50.0));
  d.tx_errors = 8;
  CHECK(watch.update(d, 61.0));
}

TEST_CASE("simulated bus: state and counters follow its faults; ENOBUFS sends are counted by the driver") {
  Rig rig(board_sensor_configs(), valve_node::ValveNodeConfig{});
  sim::SimCanBus& bus = rig.board.can();
  CanBusDiagnostics d = bus.read();
  CHECK(d.state == CanBusState::error_active);
  CHECK(d.counters_known);
  CHECK(d.tx_errors == 0);
  CHECK(d.txqueuelen == sim::SimCanBus::kDefaultTxQueueLen);
  bus.set_error_counters(100, 3);
  d = bus.read();
  CHECK(d.state == CanBusState::error_warning);
  CHECK(d.tx_errors == 100);
  CHECK(d.rx_errors == 3);
  bus.set_error_passive(true);
  CHECK(bus.read().state == CanBusState::error_passive);
  CHECK(bus.read().tx_errors == 128);
  bus.set_bus_off(true);
  CHECK(bus.read().state == CanBusState::bus_off);
  CHECK(bus.read().tx_errors == 256);
  bus.set_bus_off(false);
  CHECK(bus.read().state == CanBusState::error_active);
  CHECK(bus.read().tx_errors == 0);
  bus.set_txqueuelen(2);
  CHECK(bus.read().txqueuelen == 2);

  rig.board.advance_to(rig.now);
  REQUIRE(rig.valves.start(rig.now) == IoStatus::ok);
  CHECK(rig.valves.tx_enobufs() == 0);
  bus.inject_enobufs(3);
  CHECK(rig.valves.write_setpoints(rig.setpoints_kpa, rig.now) == WriteStatus::missed);  // RPDO1 and RPDO2
  CHECK(rig.valves.tx_enobufs() == 2);
  CHECK(rig.valves.stop() == IoStatus::no_buffer);  // NMT stop too
  CHECK(rig.valves.tx_enobufs() == 3);
  CHECK(rig.valves.status().find("(ENOBUFS) 3") != std::string::npos);
}
