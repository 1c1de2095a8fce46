// The mock devices themselves: datasheet power-up values, sampling, mux routing, the valve node's
// NMT states, heartbeat and RPDO timeout.
#include <catch2/catch.hpp>

#include "drivers/sim/sim_can_bus.hpp"
#include "drivers/sim/sim_gpio_line.hpp"
#include "drivers/sim/sim_i2c_bus.hpp"
#include "drivers/valve_node/protocol.hpp"
#include "drivers/vcnl4040/registers.hpp"
#include "fake_plant.hpp"

using namespace std::chrono_literals;
using namespace rispa::drivers;
using namespace rispa::drivers::testing;
namespace v = rispa::drivers::vcnl4040;
namespace vn = rispa::drivers::valve_node;

TEST_CASE("sim VCNL4040: power-up register values") {
  sim::SimVcnl4040 dev(0);
  CHECK(dev.register_value(v::reg::kAlsConf) == 0x0001);
  CHECK(dev.register_value(v::reg::kPsConf12) == 0x0001);
  CHECK(dev.register_value(v::reg::kPsConf3Ms) == 0x0000);
  CHECK(dev.register_value(v::reg::kPsCanc) == 0x0000);
  CHECK(dev.register_value(v::reg::kPsData) == 0x0000);
  CHECK(dev.register_value(v::reg::kId) == 0x0186);
  CHECK_FALSE(dev.powered_on());
}

TEST_CASE("sim VCNL4040: no data while PS_SD is set - then one sample per IT x duty period") {
  FakePlant plant;
  plant.distance_mm[0] = 30.0;  // far enough that 8x the reference counts stay below 65535
  sim::SimVcnl4040 dev(0);
  dev.advance_to(100ms, plant);
  CHECK(dev.register_value(v::reg::kPsData) == 0);  // shut down: nothing measured

  // 8T at 1/40: a sample every 40 ms after switch-on.
  const v::PsConf12 conf{v::Duty::d1_40, v::Persistence::p1, v::IntegrationTime::t8, false, true};
  REQUIRE(dev.write_word(v::reg::kPsConf12, v::encode(conf)) == IoStatus::ok);
  dev.advance_to(139ms, plant);
  CHECK(dev.register_value(v::reg::kPsData) == 0);
  dev.advance_to(140ms, plant);
  const auto expected = static_cast<std::uint16_t>(std::lround(FakePlant::counts_at(30.0, 8.0)));
  CHECK(dev.register_value(v::reg::kPsData) == expected);
  CHECK(plant.last_gain[0] == Approx(8.0));

  // The next sample is due at 180 ms: a change of distance shows only then.
  plant.distance_mm[0] = 35.0;
  dev.advance_to(179ms, plant);
  CHECK(dev.register_value(v::reg::kPsData) == expected);
  dev.advance_to(180ms, plant);
  CHECK(dev.register_value(v::reg::kPsData) ==
        static_cast<std::uint16_t>(std::lround(FakePlant::counts_at(35.0, 8.0))));

  // PS_CANC is subtracted.
  REQUIRE(dev.write_word(v::reg::kPsCanc, 1000) == IoStatus::ok);
  dev.advance_to(220ms, plant);
  CHECK(dev.register_value(v::reg::kPsData) ==
        static_cast<std::uint16_t>(std::lround(FakePlant::counts_at(35.0, 8.0)) - 1000));

  // Read-only registers ignore writes.
  REQUIRE(dev.write_word(v::reg::kId, 0x1234) == IoStatus::ok);
  CHECK(dev.read_word(v::reg::kId).value == 0x0186);
}

TEST_CASE("sim I2C bus: sensors answer 0x60 only through a selected mux channel") {
  FakePlant plant;
  sim::SimI2cBus bus;
  REQUIRE(bus.add_mux(0x70));
  CHECK_FALSE(bus.add_mux(0x70));
  bus.add_sensor(std::make_pair(std::uint8_t{0x70}, std::uint8_t{0}), 0);
  bus.add_sensor(std::make_pair(std::uint8_t{0x70}, std::uint8_t{3}), 1);
  CHECK(bus.read_word(0x60, v::reg::kId).status == IoStatus::address_nack);  // all channels off at power-up
  REQUIRE(bus.write_byte(0x70, 0x08) == IoStatus::ok);
  CHECK(bus.read_byte(0x70).value == 0x08);
  CHECK(bus.read_word(0x60, v::reg::kId).value == 0x0186);
  REQUIRE(bus.write_word(0x60, v::reg::kPsCanc, 7) == IoStatus::ok);
  REQUIRE(bus.write_byte(0x70, 0x01) == IoStatus::ok);
  CHECK(bus.read_word(0x60, v::reg::kPsCanc).value == 0);  // the other sensor
  REQUIRE(bus.write_byte(0x70, 0x09) == IoStatus::ok);
  CHECK(bus.read_word(0x60, v::reg::kId).status == IoStatus::data_nack);  // two parts at 0x60
  CHECK(bus.read_word(0x71, 0).status == IoStatus::address_nack);
  bus.inject_nack(1);
  CHECK(bus.read_byte(0x70).status == IoStatus::data_nack);
  CHECK(bus.read_byte(0x70).status == IoStatus::ok);
}

namespace {
struct NodeRig {
  FakePlant plant;
  sim::SimValveNode node{sim::ValveNodeSimConfig{}};
  sim::SimCanBus bus{node};
  std::chrono::nanoseconds now{0};
  std::vector<CanFrame> drain() {
    std::vector<CanFrame> frames;
    CanFrame f;
    while (bus.receive(f) == IoStatus::ok) frames.push_back(f);
    return frames;
  }
  void advance(std::chrono::nanoseconds dt) {
    now += dt;
    bus.advance_to(now, plant);
  }
  void send_setpoints(std::uint16_t raw) {
    const std::array<std::uint16_t, 4> a{raw, raw, raw, raw};
    REQUIRE(bus.send(vn::rpdo_frame(0, 0x10, a)) == IoStatus::ok);
    REQUIRE(bus.send(vn::rpdo_frame(1, 0x10, a)) == IoStatus::ok);
  }
};
}  // namespace

TEST_CASE("sim valve node: boot-up - pre-operational heartbeats every 100 ms - NMT start") {
  NodeRig r;
  r.advance(0ms);
  auto frames = r.drain();
  REQUIRE(frames.size() == 1);
  CHECK(frames[0].id == 0x710);
  CHECK(frames[0].data[0] == 0x00);  // boot-up
  int beats = 0;
  for (int i = 0; i < 10; ++i) {
    r.advance(20ms);
    for (const CanFrame& f : r.drain()) {
      CHECK(f.id == 0x710);  // no PDOs before operational
      CHECK(f.data[0] == 0x7F);
      ++beats;
    }
  }
  CHECK(beats == 2);  // at 100 and 200 ms
  REQUIRE(r.bus.send(vn::nmt_frame(vn::NmtCommand::start, 0x10)) == IoStatus::ok);
  CHECK(r.node.state() == vn::NmtState::operational);
  r.advance(20ms);
  bool tpdo1 = false;
  for (const CanFrame& f : r.drain()) tpdo1 = tpdo1 || f.id == 0x190;
  CHECK(tpdo1);
  REQUIRE(r.bus.send(vn::nmt_frame(vn::NmtCommand::stop, 0x10)) == IoStatus::ok);
  CHECK(r.node.state() == vn::NmtState::stopped);
  REQUIRE(r.bus.send(vn::nmt_frame(vn::NmtCommand::start, 0x11)) == IoStatus::ok);  // another node
  CHECK(r.node.state() == vn::NmtState::stopped);
}

TEST_CASE("sim valve node: RPDO set-points reach the plant; vented after 100 ms without RPDO") {
  NodeRig r;
  r.advance(0ms);
  REQUIRE(r.bus.send(vn::nmt_frame(vn::NmtCommand::start, 0x10)) == IoStatus::ok);
  r.send_setpoints(vn::encode_pressure(40.0, 100.0));
  r.advance(20ms);
  for (std::size_t ch = 0; ch < kChannels; ++ch)
    CHECK(r.plant.setpoint_kpa[ch] == Approx(40.0).margin(0.002));
  r.advance(80ms);  // 100 ms since the RPDO: still held
  CHECK(r.plant.setpoint_kpa[0] == Approx(40.0).margin(0.002));
  r.advance(20ms);  // 120 ms: vented
  CHECK(r.plant.setpoint_kpa[0] == 0.0);
  CHECK(r.node.rpdo_timeouts() == 1);
  r.send_setpoints(vn::encode_pressure(10.0, 100.0));
  r.advance(20ms);
  CHECK(r.plant.setpoint_kpa[0] == Approx(10.0).margin(0.002));
  // Unpowered regulators (valve_enable low) vent too.
  r.node.set_regulators_powered(false);
  r.send_setpoints(vn::encode_pressure(10.0, 100.0));
  r.advance(20ms);
  CHECK(r.plant.setpoint_kpa[0] == 0.0);
}

TEST_CASE("sim valve node: RPDOs are ignored unless operational") {
  NodeRig r;
  r.advance(0ms);
  r.send_setpoints(vn::encode_pressure(40.0, 100.0));
  r.advance(20ms);
  CHECK(r.plant.setpoint_kpa[0] == 0.0);
  CHECK(r.node.rpdos_received() == 0);
}

TEST_CASE("sim GPIO line: driven input levels queue one edge per change") {
  sim::SimGpioLine line(false);
  line.drive(true);
  line.drive(true);
  line.drive(false);
  const auto edges = line.drain_edge_events();
  CHECK(edges.value == 2);
  CHECK(line.drain_edge_events().value == 0);
  line.set_failed(true);
  CHECK(line.get_value().status == IoStatus::no_device);
}
