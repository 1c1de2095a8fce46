// Valve-node frames checked byte by byte against board.md: NMT, RPDO layout and scaling, TPDO,
// heartbeat, EMCY, SocketCAN error frames and the receive filters.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "drivers/valve_node/protocol.hpp"

using namespace rispa::drivers;
using namespace rispa::drivers::valve_node;

namespace {
void check_bytes(const CanFrame& f, std::uint32_t id, std::initializer_list<int> bytes) {
  CHECK(f.id == id);
  REQUIRE(f.length == bytes.size());
  std::size_t i = 0;
  for (int b : bytes) {
    INFO("byte " << i);
    CHECK(f.data[i++] == b);
  }
}
}  // namespace

TEST_CASE("NMT start / stop: id 0x000 - command - node") {
  check_bytes(nmt_frame(NmtCommand::start, 0x10), 0x000, {0x01, 0x10});
  check_bytes(nmt_frame(NmtCommand::stop, 0x10), 0x000, {0x02, 0x10});
  check_bytes(nmt_frame(NmtCommand::reset_node, 0x22), 0x000, {0x81, 0x22});
  const auto decoded = decode_nmt(nmt_frame(NmtCommand::start, 0x10));
  REQUIRE(decoded);
  CHECK(decoded->command == NmtCommand::start);
  CHECK(decoded->node_id == 0x10);
}

TEST_CASE("pressure scaling: 0..65535 <-> 0..full scale - rounded - clamped - NaN vents") {
  CHECK(encode_pressure(0.0, 100.0) == 0);
  CHECK(encode_pressure(100.0, 100.0) == 65535);
  CHECK(encode_pressure(50.0, 100.0) == 32768);  // 32767.5 rounds up
  CHECK(encode_pressure(25.0, 100.0) == 16384);  // 16383.75
  CHECK(encode_pressure(-5.0, 100.0) == 0);
  CHECK(encode_pressure(150.0, 100.0) == 65535);
  CHECK(encode_pressure(std::numeric_limits<double>::quiet_NaN(), 100.0) == 0);
  CHECK(decode_pressure(65535, 100.0) == Approx(100.0));
  CHECK(decode_pressure(32768, 100.0) == Approx(50.0).margin(0.001));
  for (double p = 0.0; p <= 100.0; p += 0.37)
    CHECK(decode_pressure(encode_pressure(p, 100.0), 100.0) == Approx(p).margin(100.0 / 65535));
}

TEST_CASE(
    "RPDO1 0x200+N carries channels 1-4 - RPDO2 0x300+N channels 5-8 - uint16 little-endian - 8 bytes") {
  const std::array<std::uint16_t, 4> a{0x1234, 0xABCD, 0x0000, 0xFFFF};
  check_bytes(rpdo_frame(0, 0x10, a), 0x210, {0x34, 0x12, 0xCD, 0xAB, 0x00, 0x00, 0xFF, 0xFF});
  const std::array<std::uint16_t, 4> b{0x8000, 0, 0, 0};
  check_bytes(rpdo_frame(1, 0x10, b), 0x310, {0x00, 0x80, 0, 0, 0, 0, 0, 0});
  check_bytes(tpdo_frame(0, 0x10, a), 0x190, {0x34, 0x12, 0xCD, 0xAB, 0x00, 0x00, 0xFF, 0xFF});
  check_bytes(tpdo_frame(1, 0x10, b), 0x290, {0x00, 0x80, 0, 0, 0, 0, 0, 0});
  const auto decoded = decode_pdo(rpdo_frame(0, 0x10, a));
  REQUIRE(decoded);
  CHECK(*decoded == a);
  CanFrame short_frame = tpdo_frame(0, 0x10, a);
  short_frame.length = 6;
  CHECK_FALSE(decode_pdo(short_frame));
}

TEST_CASE(
    "heartbeat 0x700+N - one byte: 0x05 operational - 0x7F pre-operational - 0x04 stopped - 0x00 boot-up") {
  check_bytes(heartbeat_frame(0x10, NmtState::operational), 0x710, {0x05});
  check_bytes(heartbeat_frame(0x10, NmtState::pre_operational), 0x710, {0x7F});
  check_bytes(heartbeat_frame(0x10, NmtState::stopped), 0x710, {0x04});
  check_bytes(heartbeat_frame(0x10, NmtState::boot_up), 0x710, {0x00});
  CHECK(decode_heartbeat(heartbeat_frame(0x10, NmtState::operational)) == NmtState::operational);
  CanFrame odd = heartbeat_frame(0x10, NmtState::operational);
  odd.data[0] = 0x33;
  CHECK_FALSE(decode_heartbeat(odd));
}

TEST_CASE("EMCY 0x080+N: error code LE - error register - 5 vendor bytes") {
  const Emcy e{0x8130, 0x11, {1, 2, 3, 4, 5}};
  check_bytes(emcy_frame(0x10, e), 0x090, {0x30, 0x81, 0x11, 1, 2, 3, 4, 5});
  const auto back = decode_emcy(emcy_frame(0x10, e));
  REQUIRE(back);
  CHECK(back->error_code == 0x8130);
  CHECK(back->error_register == 0x11);
  CHECK(back->vendor[4] == 5);
}

TEST_CASE("classification relative to the node id") {
  const std::array<std::uint16_t, 4> z{};
  CHECK(classify(tpdo_frame(0, 0x10, z), 0x10) == FrameKind::tpdo1);
  CHECK(classify(tpdo_frame(1, 0x10, z), 0x10) == FrameKind::tpdo2);
  CHECK(classify(heartbeat_frame(0x10, NmtState::operational), 0x10) == FrameKind::heartbeat);
  CHECK(classify(heartbeat_frame(0x11, NmtState::operational), 0x10) == FrameKind::other);
  CHECK(classify(emcy_frame(0x10, {}), 0x10) == FrameKind::emcy);
  CHECK(classify(nmt_frame(NmtCommand::start, 0x10), 0x10) == FrameKind::nmt);
  CanFrame extended = tpdo_frame(0, 0x10, z);
  extended.id |= CAN_EFF_FLAG;
  CHECK(classify(extended, 0x10) == FrameKind::other);
  CHECK(classify(error_frame({}), 0x10) == FrameKind::error);
}

TEST_CASE("SocketCAN error frames: bus-off - restarted - error-passive - back to error-active") {
  ControllerEvents off;
  off.bus_off = true;
  const CanFrame f = error_frame(off);
  CHECK(f.id == (CAN_ERR_FLAG | CAN_ERR_BUSOFF));
  CHECK(f.length == CAN_ERR_DLC);
  CHECK(decode_error_frame(f).bus_off);
  CHECK_FALSE(decode_error_frame(f).error_passive);

  // As the kernel sends it: controller class, data[1] = RX/TX passive.
  CanFrame passive;
  passive.id = CAN_ERR_FLAG | CAN_ERR_CRTL;
  passive.length = CAN_ERR_DLC;
  passive.data[1] = CAN_ERR_CRTL_TX_PASSIVE;
  CHECK(decode_error_frame(passive).error_passive);
  passive.data[1] = CAN_ERR_CRTL_ACTIVE;
  CHECK(decode_error_frame(passive).error_active);
  CHECK_FALSE(decode_error_frame(passive).error_passive);
  passive.data[1] = CAN_ERR_CRTL_RX_WARNING;
  CHECK(decode_error_frame(passive).warning);

  CanFrame restarted;
  restarted.id = CAN_ERR_FLAG | CAN_ERR_RESTARTED;
  restarted.length = CAN_ERR_DLC;
  CHECK(decode_error_frame(restarted).restarted);
  // A data frame is never an error frame.
  CHECK_FALSE(decode_error_frame(heartbeat_frame(0x10, NmtState::operational)).bus_off);
}

TEST_CASE("receive filters: exact standard ids of TPDO1 - TPDO2 - heartbeat - EMCY; error mask") {
  const auto filters = receive_filters(0x10);
  CHECK(filters[0].can_id == 0x190);
  CHECK(filters[1].can_id == 0x290);
  CHECK(filters[2].can_id == 0x710);
  CHECK(filters[3].can_id == 0x090);
  for (const can_filter& f : filters) CHECK(f.can_mask == (CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG));
  CHECK((kErrorMask & CAN_ERR_BUSOFF) != 0);
  CHECK((kErrorMask & CAN_ERR_CRTL) != 0);
  CHECK((kErrorMask & CAN_ERR_RESTARTED) != 0);
}
