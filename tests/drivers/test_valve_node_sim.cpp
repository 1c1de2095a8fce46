// The real valve-node driver against the simulated bus and node: start-up, pressures that reach
// the plant, feedback, and every link fault reported with its own status within one period.
#include <catch2/catch.hpp>

#include "drivers/valve_node/protocol.hpp"
#include "rig.hpp"

using namespace rispa::drivers;
using namespace rispa::drivers::testing;
namespace vn = rispa::drivers::valve_node;

namespace {
valve_node::ValveNodeConfig node_config() {
  valve_node::ValveNodeConfig c;
  c.recovery_periods = 3;
  return c;
}

// Start the node and run until the link is ok.
void bring_up(Rig& rig) {
  REQUIRE(rig.lines.set_valve_enable(true) == IoStatus::ok);
  rig.board.advance_to(rig.now);  // the node boots
  REQUIRE(rig.valves.start(rig.now) == IoStatus::ok);
  for (int i = 0; i < 20 && rig.valves.link_status() != LinkStatus::ok; ++i) rig.step();
  REQUIRE(rig.valves.link_status() == LinkStatus::ok);
}
}  // namespace

TEST_CASE("not started: the link says so and nothing is assumed") {
  Rig rig(board_sensor_configs(), node_config());
  CHECK(rig.valves.link_status() == LinkStatus::not_started);
  rig.steps(3);
  CHECK(rig.valves.poll(rig.now) == LinkStatus::not_started);
}

TEST_CASE("start-up: NMT start - operational heartbeat - then ok after recovery periods") {
  Rig rig(board_sensor_configs(), node_config());
  rig.board.advance_to(rig.now);
  REQUIRE(rig.valves.start(rig.now) == IoStatus::ok);
  CHECK(rig.board.node().state() == vn::NmtState::operational);
  CanFrame nmt;
  REQUIRE(rig.board.can().last_sent(0x000, nmt));
  CHECK(nmt.length == 2);
  CHECK(nmt.data[0] == 0x01);
  CHECK(nmt.data[1] == 0x10);
  // The first poll sees only the boot-up message: not operational yet.
  CHECK(rig.step() == LinkStatus::not_operational);
  bring_up(rig);
}

TEST_CASE("set-points reach the plant and the measured pressure comes back in the TPDOs") {
  Rig rig(board_sensor_configs(), node_config());
  bring_up(rig);
  rig.setpoints_kpa = {10.0, 20.0, 30.0, 40.0, 50.0};
  rig.steps(30);  // 0.6 s: the regulator lag (50 ms) has settled
  for (std::size_t ch = 0; ch < kChannels; ++ch) {
    INFO("channel " << ch);
    CHECK(rig.plant.setpoint_kpa[ch] == Approx(rig.setpoints_kpa[ch]).margin(0.002));
    CHECK(rig.valves.feedback(ch).status == ChannelStatus::ok);
    CHECK(rig.valves.feedback(ch).pressure_kpa == Approx(rig.setpoints_kpa[ch]).margin(0.05));
  }
  // The RPDOs on the wire, byte by byte.
  CanFrame rpdo1;
  CanFrame rpdo2;
  REQUIRE(rig.board.can().last_sent(0x210, rpdo1));
  REQUIRE(rig.board.can().last_sent(0x310, rpdo2));
  CHECK(rpdo1.length == 8);
  const std::uint16_t ch2 = vn::encode_pressure(20.0, 100.0);
  CHECK(rpdo1.data[2] == (ch2 & 0xFF));
  CHECK(rpdo1.data[3] == (ch2 >> 8));
  const std::uint16_t ch5 = vn::encode_pressure(50.0, 100.0);
  CHECK(rpdo2.data[0] == (ch5 & 0xFF));
  CHECK(rpdo2.data[1] == (ch5 >> 8));
  for (std::size_t i = 2; i < 8; ++i) CHECK(rpdo2.data[i] == 0);  // channels 6-8 vented
  CHECK(rig.valves.status().find("valve node 0x10 on can0: ok") != std::string::npos);
}

TEST_CASE("set-points are clamped to 0..full scale before the DAC") {
  Rig rig(board_sensor_configs(), node_config());
  bring_up(rig);
  rig.setpoints_kpa = {-20.0, 250.0, 0.0, 0.0, 0.0};
  rig.step();
  CanFrame rpdo1;
  REQUIRE(rig.board.can().last_sent(0x210, rpdo1));
  CHECK(rpdo1.data[0] == 0x00);
  CHECK(rpdo1.data[1] == 0x00);
  CHECK(rpdo1.data[2] == 0xFF);
  CHECK(rpdo1.data[3] == 0xFF);
}

TEST_CASE("bus-off: reported in the next period - ok again only after recovery periods") {
  Rig rig(board_sensor_configs(), node_config());
  bring_up(rig);
  rig.board.can().set_bus_off(true);
  CHECK(rig.step() == LinkStatus::bus_off);
  // While bus-off the RPDOs cannot be queued.
  CHECK(rig.valves.write_setpoints(rig.setpoints_kpa, rig.now) == WriteStatus::missed);
  rig.steps(3);
  CHECK(rig.valves.link_status() == LinkStatus::bus_off);
  rig.board.can().set_bus_off(false);  // restart-ms: "restarted" error frame
  // The last period's set-points were lost while bus-off; then 3 good periods.
  CHECK(rig.step() == LinkStatus::missed_actuation);
  CHECK(rig.step() == LinkStatus::recovering);
  CHECK(rig.step() == LinkStatus::recovering);
  CHECK(rig.step() == LinkStatus::ok);
  CHECK(rig.valves.status().find("bus-off 1") != std::string::npos);
}

TEST_CASE("error-passive is reported until the controller is error-active again") {
  Rig rig(board_sensor_configs(), node_config());
  bring_up(rig);
  rig.board.can().set_error_passive(true);
  CHECK(rig.step() == LinkStatus::error_passive);
  rig.board.can().set_error_passive(false);
  CHECK(rig.step() == LinkStatus::recovering);
}

TEST_CASE("error-passive clears when the controller falls back to error-warning (warning bits only)") {
  // Linux can_change_state() (and mcp251x) report passive -> warning with the warning bits alone;
  // CAN_ERR_CRTL_ACTIVE comes only once the counters drop below 96.
  Rig rig(board_sensor_configs(), node_config());
  bring_up(rig);
  vn::ControllerEvents passive;
  passive.error_passive = true;
  rig.board.can().deliver(vn::error_frame(passive));
  CHECK(rig.step() == LinkStatus::error_passive);
  vn::ControllerEvents warning;
  warning.warning = true;
  rig.board.can().deliver(vn::error_frame(warning));
  CHECK(rig.step() == LinkStatus::recovering);
  // An RX-overflow report says nothing about the error state: it neither sets nor clears passive.
  rig.board.can().deliver(vn::error_frame(passive));
  CHECK(rig.step() == LinkStatus::error_passive);
  vn::ControllerEvents overflow;
  overflow.overflow = true;
  rig.board.can().deliver(vn::error_frame(overflow));
  CHECK(rig.step() == LinkStatus::error_passive);
}

TEST_CASE("bus-off clears when the controller reports an on-bus state without a restarted frame") {
  Rig rig(board_sensor_configs(), node_config());
  bring_up(rig);
  vn::ControllerEvents off;
  off.bus_off = true;
  rig.board.can().deliver(vn::error_frame(off));
  CHECK(rig.step() == LinkStatus::bus_off);
  vn::ControllerEvents active;
  active.error_active = true;
  rig.board.can().deliver(vn::error_frame(active));
  CHECK(rig.step() == LinkStatus::recovering);
}

TEST_CASE("lost heartbeat: reported once the timeout passes - within one period") {
  Rig rig(board_sensor_configs(), node_config());  // heartbeat timeout 250 ms
  bring_up(rig);
  rig.board.node().set_heartbeat_lost(true);
  int periods = 0;
  while (rig.step() != LinkStatus::heartbeat_lost) {
    REQUIRE(++periods < 20);
  }
  // The last heartbeat was at most 100 ms before the fault, the timeout is 250 ms: detected in the
  // first period after 250 ms without one.
  CHECK(periods >= 7);
  CHECK(periods <= 13);
  rig.board.node().set_heartbeat_lost(false);
  while (rig.step() == LinkStatus::heartbeat_lost) {
    REQUIRE(++periods < 40);
  }
  CHECK(rig.valves.link_status() == LinkStatus::recovering);
}

TEST_CASE("EMCY: reported with its code in the next period - cleared by an error-reset EMCY") {
  Rig rig(board_sensor_configs(), node_config());
  bring_up(rig);
  rig.board.node().raise_emcy(0x8130, 0x11);  // life guard / heartbeat error
  rig.step();                                 // the node sends it during this period's advance
  CHECK(rig.step() == LinkStatus::emergency);
  CHECK(rig.valves.last_emcy_code() == 0x8130);
  rig.steps(3);
  CHECK(rig.valves.link_status() == LinkStatus::emergency);
  rig.board.node().raise_emcy(0x0000, 0x00);
  rig.step();
  CHECK(rig.step() == LinkStatus::recovering);
}

TEST_CASE("ENOBUFS: the write reports a missed actuation - counted - and the link says so next period") {
  Rig rig(board_sensor_configs(), node_config());
  bring_up(rig);
  rig.board.can().inject_enobufs(1);
  CHECK(rig.valves.write_setpoints(rig.setpoints_kpa, rig.now) == WriteStatus::missed);
  CHECK(rig.valves.missed_actuations() == 1);
  CHECK(rig.valves.poll(rig.now) == LinkStatus::missed_actuation);
  CHECK(rig.valves.write_setpoints(rig.setpoints_kpa, rig.now) == WriteStatus::ok);
  CHECK(rig.valves.poll(rig.now) == LinkStatus::recovering);
}

TEST_CASE("a valve stuck open is reported stuck_open on its channel within one period") {
  Rig rig(board_sensor_configs(), node_config());
  bring_up(rig);
  rig.setpoints_kpa = {20.0, 20.0, 20.0, 20.0, 20.0};
  rig.steps(30);
  REQUIRE(rig.valves.feedback(3).status == ChannelStatus::ok);
  rig.board.node().set_stuck_open(3, true);
  rig.step();  // the next TPDO carries full pressure
  rig.step();
  CHECK(rig.valves.feedback(3).status == ChannelStatus::stuck_open);
  CHECK(rig.valves.feedback(3).pressure_kpa == Approx(100.0));
  CHECK(rig.plant.setpoint_kpa[3] == Approx(100.0));  // applied to the plant too
  CHECK(rig.valves.feedback(2).status == ChannelStatus::ok);
}

TEST_CASE("falling set-points with regulator lag are not mistaken for a stuck valve") {
  Rig rig(board_sensor_configs(), node_config());
  bring_up(rig);
  rig.setpoints_kpa = {50.0, 50.0, 50.0, 50.0, 50.0};
  rig.steps(30);
  rig.setpoints_kpa = {0.0, 0.0, 0.0, 0.0, 0.0};
  for (int i = 0; i < 30; ++i) {
    rig.step();
    for (std::size_t ch = 0; ch < kChannels; ++ch) CHECK(rig.valves.feedback(ch).status == ChannelStatus::ok);
  }
}

TEST_CASE("a node reset is noticed by its heartbeat and the node started again") {
  Rig rig(board_sensor_configs(), node_config());
  bring_up(rig);
  rig.board.node().reset();
  LinkStatus worst = LinkStatus::ok;
  for (int i = 0; i < 10; ++i) {
    const LinkStatus s = rig.step();
    if (s == LinkStatus::not_operational) worst = s;
  }
  CHECK(worst == LinkStatus::not_operational);
  CHECK(rig.board.node().state() == vn::NmtState::operational);
  rig.steps(10);
  CHECK(rig.valves.link_status() == LinkStatus::ok);
}

TEST_CASE("stop() vents: NMT stop - the node's outputs go to zero") {
  Rig rig(board_sensor_configs(), node_config());
  bring_up(rig);
  rig.setpoints_kpa = {30.0, 30.0, 30.0, 30.0, 30.0};
  rig.steps(5);
  CHECK(rig.plant.setpoint_kpa[0] > 29.0);
  REQUIRE(rig.valves.stop() == IoStatus::ok);
  rig.board.advance_to(rig.now += Rig::kPeriod);
  CHECK(rig.board.node().state() == vn::NmtState::stopped);
  CHECK(rig.plant.setpoint_kpa[0] == 0.0);
}

TEST_CASE("a write gap longer than the node's RPDO timeout is counted and the node vents") {
  Rig rig(board_sensor_configs(), node_config());
  bring_up(rig);
  rig.setpoints_kpa = {30.0, 30.0, 30.0, 30.0, 30.0};
  rig.steps(3);
  CHECK(rig.valves.late_writes() == 0);
  // A stalled loop: 140 ms without set-points.
  for (int i = 0; i < 7; ++i) rig.board.advance_to(rig.now += Rig::kPeriod);
  CHECK(rig.plant.setpoint_kpa[0] == 0.0);
  rig.step();
  CHECK(rig.valves.late_writes() == 1);
  rig.step();
  CHECK(rig.plant.setpoint_kpa[0] > 29.0);
}

TEST_CASE("valve_enable low unpowers the regulators: the plant sees zero") {
  Rig rig(board_sensor_configs(), node_config());
  bring_up(rig);
  rig.setpoints_kpa = {30.0, 30.0, 30.0, 30.0, 30.0};
  rig.steps(2);
  CHECK(rig.plant.setpoint_kpa[1] > 29.0);
  REQUIRE(rig.lines.set_valve_enable(false) == IoStatus::ok);
  rig.step();
  CHECK(rig.plant.setpoint_kpa[1] == 0.0);
}

TEST_CASE("configuration validation") {
  valve_node::ValveNodeConfig c;
  CHECK_FALSE(c.validate());
  c.channel_count = 9;
  CHECK(c.validate());
  c = {};
  c.node_id = 0;
  CHECK(c.validate());
  c = {};
  c.full_scale_kpa = 0.0;
  CHECK(c.validate());
  sim::SimValveNode node{sim::ValveNodeSimConfig{}};
  sim::SimCanBus bus{node};
  c = {};
  c.heartbeat_timeout_ms = 0;
  CHECK_THROWS_AS(valve_node::ValveNode(c, bus), std::invalid_argument);
}
