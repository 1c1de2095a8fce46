// The Linux backends against real kernel interfaces. Each test needs a device this machine may
// lack (/dev/i2c-N with i2c-stub, a vcan/can interface, /dev/gpiochipN) and is reported skipped
// with the reason when it is absent. Select them with RISPA_I2C_BUS, RISPA_CAN_IF, RISPA_GPIO_CHIP
// (defaults /dev/i2c-0, vcan0, gpiochip0). The kernel-labelled test tests/drivers/kernel/run_in_qemu.sh
// boots Debian's kernel with vcan and i2c-stub under qemu and runs the I2C and CAN ones there.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "drivers/gpio/config.hpp"
#include "drivers/linux/linux_can_socket.hpp"
#include "drivers/linux/linux_gpio_line.hpp"
#include "drivers/linux/linux_i2c_bus.hpp"
#include "drivers/tca9548a/tca9548a.hpp"
#include "drivers/valve_node/protocol.hpp"
#include "drivers/valve_node/valve_node.hpp"
#include "drivers/vcnl4040/vcnl4040.hpp"
#include "../support/skip.hpp"

using namespace rispa::drivers;
using namespace std::chrono_literals;
namespace vn = rispa::drivers::valve_node;

namespace {
std::string env_or(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? v : fallback;
}
std::string i2c_path() { return env_or("RISPA_I2C_BUS", "/dev/i2c-0"); }
std::string can_if() { return env_or("RISPA_CAN_IF", "vcan0"); }
std::string gpio_chip() { return env_or("RISPA_GPIO_CHIP", "gpiochip0"); }

void require_i2c() {
  if (!std::filesystem::exists(i2c_path())) {
    rispa::testing::skip_test(i2c_path() + " absent (needs i2c-dev and i2c-stub chip_addr=0x60,0x70)");
  }
}
void require_can() {
  if (!linux_backend::can_interface_exists(can_if())) rispa::testing::skip_test("CAN interface " + can_if() + " absent");
}
}  // namespace

TEST_CASE("linux I2C: SMBus word and byte transfers to i2c-stub at 0x60") {
  require_i2c();
  linux_backend::LinuxI2cBus bus(i2c_path());
  REQUIRE(bus.write_word(0x60, 0x05, 0xBEEF) == IoStatus::ok);
  const auto r = bus.read_word(0x60, 0x05);
  REQUIRE(r.ok());
  CHECK(r.value == 0xBEEF);
  // No device at 0x61: real adapters report the missing address ACK as ENXIO, i2c-stub as ENODEV.
  const IoStatus absent = bus.read_word(0x61, 0x00).status;
  CHECK((absent == IoStatus::address_nack || absent == IoStatus::no_device));
}

TEST_CASE("linux I2C: the VCNL4040 driver initialises a register file at 0x60 and reads PS_DATA") {
  require_i2c();
  linux_backend::LinuxI2cBus bus(i2c_path());
  // i2c-stub is a plain register file: give it the VCNL4040's ID and a PS_DATA value.
  REQUIRE(bus.write_word(0x60, vcnl4040::reg::kId, vcnl4040::kDeviceId) == IoStatus::ok);
  REQUIRE(bus.write_word(0x60, vcnl4040::reg::kPsData, 1234) == IoStatus::ok);
  vcnl4040::SensorConfig config;
  config.bus_path = i2c_path();
  config.calibration = {{5000, 1.0}, {1000, 10.0}};
  config.stuck_periods = 0;
  config.recovery_periods = 1;
  vcnl4040::Vcnl4040 sensor(config, bus, nullptr);
  REQUIRE(sensor.init() == SensorStatus::ok);
  for (const auto& w : vcnl4040::init_table(config)) CHECK(bus.read_word(0x60, w.reg).value == w.value);
  const RangeReading reading = sensor.collect();
  CHECK(reading.status == SensorStatus::ok);
  CHECK(reading.counts == 1234);
}

TEST_CASE("linux I2C: TCA9548A select with read-back through i2c-stub at 0x70") {
  require_i2c();
  linux_backend::LinuxI2cBus bus(i2c_path());
  // i2c-stub's send byte sets its register pointer and receive byte returns that register's low
  // byte, so a register holding its own address reads back like the mux's control register.
  for (std::uint8_t ch = 0; ch < 8; ++ch) {
    const auto control = tca9548a::Tca9548a::control_byte(ch);
    REQUIRE(bus.write_word(0x70, control, control) == IoStatus::ok);
  }
  tca9548a::MuxBus shared;
  tca9548a::Tca9548a mux(bus, 0x70, shared);
  CHECK(mux.select(3) == IoStatus::ok);
  CHECK(mux.select(3) == IoStatus::ok);
  CHECK(mux.select_writes() == 1);  // cached
  CHECK(mux.select(5) == IoStatus::ok);
  CHECK(mux.select_writes() == 2);
  // A read-back that differs from the written byte is a mismatch, and the cache is dropped.
  REQUIRE(bus.write_word(0x70, tca9548a::Tca9548a::control_byte(6), 0x00) == IoStatus::ok);
  CHECK(mux.select(6) == IoStatus::mismatch);
  CHECK(mux.errors() == 1);
}

TEST_CASE("linux CAN: the valve-node driver's frames on the wire and its feedback from a peer") {
  require_can();
  // The peer plays the node: it sees everything, the driver only its filtered ids.
  const can_filter all{0, 0};
  linux_backend::LinuxCanSocket peer(can_if(), std::span(&all, 1), 0);
  const auto filters = vn::receive_filters(0x10);
  linux_backend::LinuxCanSocket socket(can_if(), filters, vn::kErrorMask);
  vn::ValveNodeConfig config;
  config.interface = can_if();
  config.recovery_periods = 1;
  vn::ValveNode node(config, socket);

  REQUIRE(node.start(0ns) == IoStatus::ok);
  CanFrame f;
  REQUIRE(peer.receive(f) == IoStatus::ok);
  CHECK(f.id == 0x000);
  CHECK(f.data[0] == 0x01);
  CHECK(f.data[1] == 0x10);

  const std::array<double, 5> setpoints{25.0, 0.0, 0.0, 0.0, 100.0};
  REQUIRE(node.write_setpoints(setpoints, 0ns) == WriteStatus::ok);
  REQUIRE(peer.receive(f) == IoStatus::ok);
  CHECK(f.id == 0x210);
  CHECK(f.length == 8);
  CHECK(f.data[0] == 0x00);
  CHECK(f.data[1] == 0x40);
  REQUIRE(peer.receive(f) == IoStatus::ok);
  CHECK(f.id == 0x310);
  CHECK(f.data[0] == 0xFF);
  CHECK(f.data[1] == 0xFF);
  CHECK(peer.receive(f) == IoStatus::would_block);

  // A frame for another node is filtered out; the node's heartbeat and TPDO arrive.
  REQUIRE(peer.send(vn::heartbeat_frame(0x11, vn::NmtState::operational)) == IoStatus::ok);
  REQUIRE(peer.send(vn::heartbeat_frame(0x10, vn::NmtState::operational)) == IoStatus::ok);
  const std::array<std::uint16_t, 4> raw{0x4000, 0, 0, 0};  // 25 kPa: what was commanded
  REQUIRE(peer.send(vn::tpdo_frame(0, 0x10, raw)) == IoStatus::ok);
  REQUIRE(peer.send(vn::tpdo_frame(1, 0x10, raw)) == IoStatus::ok);
  CHECK(node.poll(10ms) == LinkStatus::ok);
  CHECK(node.feedback(0).pressure_kpa == Approx(25.0).margin(0.01));
  CHECK(node.feedback(0).status == ChannelStatus::ok);
  CHECK(node.status().find("frames received 3") != std::string::npos);
}

TEST_CASE("linux GPIO: lines requested with their safe defaults") {
  if (!linux_backend::gpio_chip_exists(gpio_chip())) rispa::testing::skip_test("GPIO chip " + gpio_chip() + " absent");
  linux_backend::LinuxGpioChip chip(gpio_chip());
  gpio::GpioConfig config;
  config.valve_enable.offset = 0;
  config.estop.offset = 1;
  auto enable = linux_backend::LinuxGpioLine::output(chip, config.valve_enable, config.consumer, false);
  CHECK_FALSE(enable->get_value().value);
  CHECK(enable->set_value(true) == IoStatus::ok);
  auto estop = linux_backend::LinuxGpioLine::edge_input(chip, config.estop, config.consumer, true);
  CHECK(estop->drain_edge_events().ok());
}

TEST_CASE("linux backends report a missing device with its name") {
  try {
    linux_backend::LinuxI2cBus bus("/dev/i2c-does-not-exist");
    FAIL("no exception");
  } catch (const std::system_error& e) {
    CHECK(std::string(e.what()).find("/dev/i2c-does-not-exist") != std::string::npos);
  }
  CHECK_FALSE(linux_backend::can_interface_exists("nocan7"));
  CHECK_THROWS_AS(linux_backend::LinuxCanSocket("nocan7", {}, 0), std::system_error);
  CHECK_FALSE(linux_backend::gpio_chip_exists("/dev/gpiochip-does-not-exist"));
}
