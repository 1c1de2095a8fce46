// The i2c-dev backend and the VCNL4040 / TCA9548A drivers against i2c-stub in a real kernel:
// i2c-stub chip_addr=0x60,0x70 is an SMBus register file at the sensor's and the mux's address.
// The guest's init preloads the VCNL4040 ID word and the init check relies on it: the checks before it
// leave register 0x0C alone, and a check that changes it restores it. Every other check sets the
// registers it relies on. Expected register values are literals from the datasheet, not the driver's
// own tables, so a wrong bit in the driver cannot agree with itself.
#include <array>
#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "drivers/linux/linux_i2c_bus.hpp"
#include "drivers/tca9548a/tca9548a.hpp"
#include "drivers/vcnl4040/registers.hpp"
#include "drivers/vcnl4040/vcnl4040.hpp"
#include "drivers/vcnl4040/vcnl4040_array.hpp"
#include "guest_environment.hpp"

using namespace rispa::drivers;
namespace v = rispa::drivers::vcnl4040;
using rispa::kernel_checks::i2c_bus_path;

namespace {
constexpr std::uint8_t kSensor = 0x60;
constexpr std::uint8_t kMux = 0x70;
constexpr std::uint16_t kOtherPartId = 0x1058;  // what another part at 0x60 might answer

v::SensorConfig sensor_config() {
  v::SensorConfig config;
  config.name = "hcs1";
  config.bus_path = i2c_bus_path();
  config.calibration = {{5000, 1.0}, {1000, 10.0}};
  config.stuck_periods = 0;  // the stub's PS_DATA only changes when a check writes it
  config.recovery_periods = 1;
  return config;
}

// i2c-stub answers SMBus receive byte with the low byte of the register its pointer (set by send
// byte) points at, then advances the pointer. With register r holding r, a control byte written reads
// back as itself, like the real mux's control register, and a second raw read gives it plus one.
void make_stub_answer_like_a_mux(linux_backend::LinuxI2cBus& bus) {
  for (unsigned r = 0; r < 256; ++r) {
    REQUIRE(bus.write_word(kMux, static_cast<std::uint8_t>(r), static_cast<std::uint16_t>(r)) ==
            IoStatus::ok);
  }
}
}  // namespace

TEST_CASE("i2c: SMBus word transfers to i2c-stub at 0x60 and an absent address reported as such") {
  rispa::kernel_checks::require_i2c();
  linux_backend::LinuxI2cBus bus(i2c_bus_path());
  for (const std::uint16_t value : std::array<std::uint16_t, 4>{0x0000, 0xBEEF, 0xFFFF, 0x0186}) {
    REQUIRE(bus.write_word(kSensor, 0x05, value) == IoStatus::ok);
    const auto r = bus.read_word(kSensor, 0x05);
    REQUIRE(r.ok());
    CHECK(r.value == value);
  }
  // No device at 0x61: real adapters report the missing address ACK as ENXIO, i2c-stub as ENODEV.
  const IoStatus absent = bus.read_word(0x61, 0x00).status;
  CHECK((absent == IoStatus::address_nack || absent == IoStatus::no_device));
  CHECK(bus.errors() == 1);
}

TEST_CASE("i2c: VCNL4040 init checks the ID and writes and reads back every register of its table") {
  rispa::kernel_checks::require_i2c();
  linux_backend::LinuxI2cBus bus(i2c_bus_path());
  {
    INFO("the ID word is preloaded by the guest's init: i2cset -y N 0x60 0x0c 0x0186 w");
    REQUIRE(bus.read_word(kSensor, v::reg::kId).value == v::kDeviceId);
  }
  // Power-up values that the init must overwrite whole.
  for (const auto& w : v::init_table(sensor_config()))
    REQUIRE(bus.write_word(kSensor, w.reg, 0xA5A5) == IoStatus::ok);
  v::Vcnl4040 sensor(sensor_config(), bus, nullptr);
  const std::uint64_t before = bus.transfers();
  REQUIRE(sensor.init() == SensorStatus::ok);
  const auto table = v::init_table(sensor_config());
  // One ID read, then each register written and read back.
  CHECK(bus.transfers() - before == 1 + 2 * table.size());
  for (const auto& w : table) {
    INFO("register 0x" << std::hex << int{w.reg});
    CHECK(bus.read_word(kSensor, w.reg).value == w.value);
  }
  // The words themselves (datasheet): ALS_CONF 0x0001 (ALS shut down); PS_CONF1/2 0x0800 = PS_SD 0
  // (on), 1T, duty 1/40, persistence 1, PS_HD 1 (16-bit output).
  CHECK(bus.read_word(kSensor, 0x00).value == 0x0001);
  CHECK(bus.read_word(kSensor, 0x03).value == 0x0800);
}

TEST_CASE("i2c: VCNL4040 PS_DATA values written into the stub are read as counts and distances") {
  rispa::kernel_checks::require_i2c();
  linux_backend::LinuxI2cBus bus(i2c_bus_path());
  REQUIRE(bus.write_word(kSensor, v::reg::kId, v::kDeviceId) == IoStatus::ok);
  REQUIRE(bus.write_word(kSensor, v::reg::kPsData, 0) == IoStatus::ok);
  v::Vcnl4040 sensor(sensor_config(), bus, nullptr);
  REQUIRE(sensor.init() == SensorStatus::ok);
  // PS_DATA still at its power-up 0: the first sample has not completed.
  CHECK(sensor.collect().status == SensorStatus::not_initialised);

  struct Sample {
    std::uint16_t counts;
    double distance_mm;  // from the calibration (5000 -> 1 mm, 1000 -> 10 mm, clamped)
  };
  for (const Sample s : {Sample{5000, 1.0}, Sample{3000, 5.5}, Sample{1000, 10.0}, Sample{1234, 9.4735},
                         Sample{65000, 1.0}, Sample{1, 10.0}}) {
    REQUIRE(bus.write_word(kSensor, v::reg::kPsData, s.counts) == IoStatus::ok);
    const RangeReading r = sensor.collect();
    INFO("PS_DATA " << s.counts);
    CHECK(r.status == SensorStatus::ok);
    CHECK(r.counts == s.counts);
    CHECK(r.distance_mm == Approx(s.distance_mm).margin(1e-4));
  }
  REQUIRE(bus.write_word(kSensor, v::reg::kPsData, 0xFFFF) == IoStatus::ok);
  CHECK(sensor.collect().status == SensorStatus::saturated);
  // PS_SD set again (the part was reset): caught by the PS_CONF1/2 read-back and re-initialised.
  REQUIRE(bus.write_word(kSensor, v::reg::kPsConf12, 0x0001) == IoStatus::ok);
  CHECK(sensor.collect().status == SensorStatus::config_mismatch);
  CHECK(bus.read_word(kSensor, v::reg::kPsConf12).value == v::init_table(sensor_config()).back().value);
  REQUIRE(bus.write_word(kSensor, v::reg::kPsData, 2000) == IoStatus::ok);
  CHECK(sensor.collect().counts == 2000);
}

TEST_CASE("i2c: VCNL4040 with a wrong ID is refused and accepted once the right part answers") {
  rispa::kernel_checks::require_i2c();
  linux_backend::LinuxI2cBus bus(i2c_bus_path());
  REQUIRE(bus.write_word(kSensor, v::reg::kId, kOtherPartId) == IoStatus::ok);
  REQUIRE(bus.write_word(kSensor, v::reg::kPsConf12, 0x0001) == IoStatus::ok);
  v::Vcnl4040 sensor(sensor_config(), bus, nullptr);
  CHECK(sensor.init() == SensorStatus::wrong_id);
  CHECK(sensor.collect().status == SensorStatus::wrong_id);
  // Refused before any write: the other part's registers are untouched.
  CHECK(bus.read_word(kSensor, v::reg::kPsConf12).value == 0x0001);
  CHECK(sensor.status().find("wrong id 2") != std::string::npos);

  REQUIRE(bus.write_word(kSensor, v::reg::kId, v::kDeviceId) == IoStatus::ok);
  REQUIRE(bus.write_word(kSensor, v::reg::kPsData, 3000) == IoStatus::ok);
  CHECK(sensor.collect().status == SensorStatus::not_initialised);  // configured in this period
  const RangeReading r = sensor.collect();
  CHECK(r.status == SensorStatus::ok);
  CHECK(r.counts == 3000);
}

TEST_CASE("i2c: TCA9548A channel writes are read back and a differing read-back is a mismatch") {
  rispa::kernel_checks::require_i2c();
  linux_backend::LinuxI2cBus bus(i2c_bus_path());
  make_stub_answer_like_a_mux(bus);
  tca9548a::MuxBus shared;
  tca9548a::Tca9548a mux(bus, kMux, shared);
  for (std::uint8_t ch = 0; ch < 8; ++ch) {
    INFO("channel " << int{ch});
    CHECK(mux.select(ch) == IoStatus::ok);
    // The byte on the wire was bit `ch` alone: the stub's pointer sits just past it.
    CHECK(int{bus.read_byte(kMux).value} == (1 << ch) + 1);
  }
  CHECK(mux.select_writes() == 8);
  CHECK(mux.select(7) == IoStatus::ok);
  CHECK(mux.select_writes() == 8);                            // already selected: no bus traffic
  REQUIRE(bus.write_word(kMux, 0x40, 0x00) == IoStatus::ok);  // channel 6 reads back 0
  CHECK(mux.select(6) == IoStatus::mismatch);
  CHECK(mux.errors() == 1);
  CHECK(mux.select(6) == IoStatus::mismatch);  // the cache was dropped: selected again
  CHECK(mux.errors() == 2);
}

TEST_CASE("i2c: five VCNL4040 behind the TCA9548A read as one sensor array") {
  rispa::kernel_checks::require_i2c();
  linux_backend::LinuxI2cBus bus(i2c_bus_path());
  make_stub_answer_like_a_mux(bus);
  REQUIRE(bus.write_word(kSensor, v::reg::kId, v::kDeviceId) == IoStatus::ok);
  REQUIRE(bus.write_word(kSensor, v::reg::kPsData, 4000) == IoStatus::ok);
  // The stub has one register file at 0x60 whatever the channel: every sensor sees the same one.
  std::vector<v::SensorConfig> configs;
  for (std::uint8_t ch = 0; ch < 5; ++ch) {
    v::SensorConfig c = sensor_config();
    c.name = "hcs" + std::to_string(ch + 1);
    c.mux = v::MuxChannel{kMux, ch};
    configs.push_back(c);
  }
  v::Vcnl4040Array array(configs, [&](const std::string&) -> I2cBus& { return bus; });
  for (const SensorStatus s : array.init()) CHECK(s == SensorStatus::ok);
  std::array<RangeReading, 5> readings{};
  array.read(readings);
  for (const RangeReading& r : readings) {
    CHECK(r.status == SensorStatus::ok);
    CHECK(r.counts == 4000);
    CHECK(r.distance_mm == Approx(3.25));
  }
  // Each sensor's channel selected and read back once for its init and once for its reading.
  INFO(array.status());
  CHECK(array.status().find("tca9548a 0x70: select writes 10, errors 0") != std::string::npos);
}
