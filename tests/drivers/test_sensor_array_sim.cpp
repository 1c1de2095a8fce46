// The real VCNL4040 and TCA9548A drivers against the simulated bus: initialisation, counts that
// follow the plant, and every sensor fault reported with its own status within one period.
#include <catch2/catch.hpp>

#include "drivers/vcnl4040/registers.hpp"
#include "rig.hpp"

using namespace rispa::drivers;
using namespace rispa::drivers::testing;

namespace {
// Keeps the targets moving slightly (a new value every period) so healthy sensors never look stuck.
void wiggle(Rig& rig, int period) {
  for (std::size_t i = 0; i < kChannels; ++i)
    rig.plant.distance_mm[i] = 8.0 + static_cast<double>(i) + 0.01 * period;
}
// Initialise, then run until every sensor has had its recovery periods.
void settle(Rig& rig) {
  for (SensorStatus s : rig.sensors.init()) REQUIRE(s == SensorStatus::ok);
  for (int k = 0; k < 6; ++k) {
    wiggle(rig, k);
    rig.step();
  }
  for (const RangeReading& r : rig.readings) REQUIRE(r.status == SensorStatus::ok);
}
}  // namespace

TEST_CASE("init configures every sensor behind the mux and switches it on") {
  Rig rig;
  for (SensorStatus s : rig.sensors.init()) CHECK(s == SensorStatus::ok);
  for (std::size_t i = 0; i < kChannels; ++i) {
    const sim::SimVcnl4040& dev = rig.board.sensor(i);
    CHECK(dev.powered_on());
    const auto table = vcnl4040::init_table(rig.configs[i]);
    for (const auto& w : table) CHECK(dev.register_value(w.reg) == w.value);
  }
  // The last sensor initialised is the one selected.
  CHECK(rig.board.i2c("/dev/i2c-1").mux_control(0x70) == 0x10);
}

TEST_CASE("no data in the period of switch-on - then counts and mm follow the plant") {
  Rig rig;
  for (std::size_t i = 0; i < kChannels; ++i) rig.plant.distance_mm[i] = 5.0 + 3.0 * static_cast<double>(i);
  rig.sensors.init();
  // Before the first advance no sample exists: PS_DATA is still 0.
  CHECK(rig.board.sensor(0).register_value(vcnl4040::reg::kPsData) == 0);
  rig.steps(6);
  for (std::size_t i = 0; i < kChannels; ++i) {
    INFO("sensor " << i);
    CHECK(rig.readings[i].status == SensorStatus::ok);
    CHECK(rig.readings[i].counts ==
          static_cast<std::uint16_t>(std::lround(FakePlant::counts_at(rig.plant.distance_mm[i], 1.0))));
    CHECK(rig.readings[i].distance_mm == Approx(rig.plant.distance_mm[i]).margin(0.05));
  }
  // Move one target: the next period's reading follows.
  rig.plant.distance_mm[2] = 20.0;
  rig.steps(2);
  CHECK(rig.readings[2].distance_mm == Approx(20.0).margin(0.05));
}

TEST_CASE("a slow sample period: no reading - and no good period - before the first sample") {
  // 8T at duty 1/160: the first sample completes 160 ms (8 periods) after switch-on. Until then
  // PS_DATA holds its power-up 0, which must not count towards recovery or be reported valid.
  auto configs = board_sensor_configs();
  configs.resize(1);
  configs[0].integration_time = vcnl4040::IntegrationTime::t8;
  configs[0].duty = vcnl4040::Duty::d1_160;
  Rig rig(configs);
  rig.plant.distance_mm[0] = 30.0;  // gain 8 (8T): 17 000 counts, inside the 16-bit range
  REQUIRE(rig.sensors.init()[0] == SensorStatus::ok);
  int periods = 0;
  for (; periods < 7; ++periods) {
    rig.step();
    INFO("period " << periods);
    CHECK(rig.readings[0].status == SensorStatus::not_initialised);
    CHECK_FALSE(rig.readings[0].healthy());
  }
  // The first sample is taken during the 8th period; then recovery_periods (3) good ones.
  for (int good = 0; good < 6 && rig.readings[0].status != SensorStatus::ok; ++good) rig.step();
  REQUIRE(rig.readings[0].status == SensorStatus::ok);
  CHECK(rig.readings[0].counts == static_cast<std::uint16_t>(std::lround(FakePlant::counts_at(30.0, 8.0))));
}

TEST_CASE("counts scale with integration time - LED current and pulses from the configuration") {
  auto configs = board_sensor_configs();
  configs[1].integration_time = vcnl4040::IntegrationTime::t2;
  configs[1].led_current = vcnl4040::LedCurrent::ma100;
  configs[1].multi_pulse = vcnl4040::MultiPulse::p2;
  Rig rig(configs);
  rig.plant.distance_mm.fill(30.0);
  rig.sensors.init();
  rig.steps(3);
  CHECK(rig.plant.last_gain[0] == Approx(1.0));
  CHECK(rig.plant.last_gain[1] == Approx(2.0 * 2.0 * 2.0));
  CHECK(rig.readings[1].counts == static_cast<std::uint16_t>(std::lround(FakePlant::counts_at(30.0, 8.0))));
}

TEST_CASE("12-bit output saturates at 4095 - 16-bit at 65535") {
  auto configs = board_sensor_configs();
  configs[0].output_16bit = false;
  Rig rig(configs);
  rig.plant.distance_mm.fill(1.0);  // very close: beyond the range
  rig.plant.distance_mm[1] = 0.0;
  rig.sensors.init();
  rig.steps(2);
  CHECK(rig.readings[0].counts == 4095);
  CHECK(rig.readings[0].status == SensorStatus::saturated);
  CHECK(rig.readings[1].counts == 65535);
  CHECK(rig.readings[1].status == SensorStatus::saturated);
}

TEST_CASE("one-shot NACK: reported nack in that period - healthy after recovery_periods good ones") {
  Rig rig;
  settle(rig);
  rig.board.i2c("/dev/i2c-1").inject_nack(1);  // hits the first transfer of the next period: sensor 0
  wiggle(rig, 0);
  rig.step();
  CHECK(rig.readings[0].status ==
        SensorStatus::mux_error);  // the mux select (sensor 0's first transfer) failed
  for (std::size_t i = 1; i < kChannels; ++i) CHECK(rig.readings[i].status == SensorStatus::ok);
  // recovery_periods = 3: recovering twice, ok on the third good period.
  wiggle(rig, 1);
  rig.step();
  CHECK(rig.readings[0].status == SensorStatus::recovering);
  wiggle(rig, 2);
  rig.step();
  CHECK(rig.readings[0].status == SensorStatus::recovering);
  wiggle(rig, 3);
  rig.step();
  CHECK(rig.readings[0].status == SensorStatus::ok);
}

TEST_CASE("a NACK on the data read is reported as nack; the mux is selected again afterwards") {
  auto configs = board_sensor_configs();
  configs.resize(1);
  Rig rig(configs);
  auto& bus = rig.board.i2c("/dev/i2c-1");
  REQUIRE(rig.sensors.init()[0] == SensorStatus::ok);
  for (int k = 0; k < 5; ++k) {
    wiggle(rig, k);
    rig.step();
  }
  REQUIRE(rig.readings[0].status == SensorStatus::ok);
  // One sensor: the channel stays selected, so a period is PS_CONF1/2 + PS_DATA.
  std::uint64_t before = bus.transfers();
  wiggle(rig, 5);
  rig.step();
  CHECK(bus.transfers() - before == 2);
  // NACK the PS_DATA read (the second transfer).
  bus.inject_nack(1, 1);
  wiggle(rig, 6);
  rig.step();
  CHECK(rig.readings[0].status == SensorStatus::nack);
  // The next period selects the channel again: write + read-back + 2 reads.
  before = bus.transfers();
  const std::uint64_t mux_writes = bus.mux_writes();
  wiggle(rig, 7);
  rig.step();
  CHECK(bus.transfers() - before == 4);
  CHECK(bus.mux_writes() - mux_writes == 1);
  CHECK(rig.readings[0].status == SensorStatus::recovering);
}

TEST_CASE("NACKs by rate are reported per sensor and never throw the other sensors off") {
  Rig rig;
  settle(rig);
  rig.board.i2c("/dev/i2c-1").set_nack_rate(0.05, 42);
  int faulted = 0;
  for (int k = 0; k < 200; ++k) {
    wiggle(rig, k);
    rig.step();
    for (std::size_t i = 0; i < kChannels; ++i) {
      const RangeReading& r = rig.readings[i];
      if (r.status == SensorStatus::nack || r.status == SensorStatus::mux_error) ++faulted;
      // Whenever a reading claims to be valid it is this sensor's (no channel mix-up).
      if (r.status == SensorStatus::ok || r.status == SensorStatus::recovering) {
        CHECK(r.distance_mm == Approx(rig.plant.distance_mm[i]).margin(0.3));
      }
    }
  }
  CHECK(faulted > 20);
  rig.board.i2c("/dev/i2c-1").set_nack_rate(0.0);
  for (int k = 0; k < 4; ++k) {
    wiggle(rig, k);
    rig.step();
  }
  for (const RangeReading& r : rig.readings) CHECK(r.status == SensorStatus::ok);
}

TEST_CASE("a stuck sensor is reported stuck after stuck_periods unchanged readings") {
  auto configs = board_sensor_configs();
  for (auto& c : configs) c.stuck_periods = 4;
  Rig rig(configs);
  settle(rig);
  rig.board.sensor(3).set_faults({.stuck = true});
  // The frozen value is read once as new, then 4 more times unchanged.
  int k = 10;
  for (int unchanged = 0; unchanged < 4; ++unchanged) {
    wiggle(rig, k++);
    rig.step();
    CHECK(rig.readings[3].status == SensorStatus::ok);
  }
  wiggle(rig, k++);
  rig.step();
  CHECK(rig.readings[3].status == SensorStatus::stuck);
  CHECK(rig.readings[2].status == SensorStatus::ok);
  rig.board.sensor(3).set_faults({});
  wiggle(rig, k++);
  rig.step();  // still the frozen sample: the next one is taken at the end of this period
  CHECK(rig.readings[3].status == SensorStatus::stuck);
  for (int good = 1; good <= 3; ++good) {
    wiggle(rig, k++);
    rig.step();
    CHECK(rig.readings[3].status == (good < 3 ? SensorStatus::recovering : SensorStatus::ok));
  }
}

TEST_CASE("a disconnected sensor is reported in the next period and re-initialised on reconnection") {
  Rig rig;
  settle(rig);
  rig.board.sensor(1).set_faults({.disconnected = true});
  int k = 0;
  for (; k < 3; ++k) {
    wiggle(rig, k);
    rig.step();
    CHECK(rig.readings[1].status == SensorStatus::disconnected);
    CHECK(rig.readings[0].status == SensorStatus::ok);
    CHECK(rig.readings[2].status == SensorStatus::ok);
  }
  rig.board.sensor(1).set_faults({});  // comes back powered up with PS_SD = 1
  CHECK_FALSE(rig.board.sensor(1).powered_on());
  wiggle(rig, k++);
  rig.step();
  CHECK(rig.readings[1].status == SensorStatus::not_initialised);  // configured this period
  CHECK(rig.board.sensor(1).powered_on());
  for (int good = 1; good <= 3; ++good) {
    wiggle(rig, k++);
    rig.step();
    CHECK(rig.readings[1].status == (good < 3 ? SensorStatus::recovering : SensorStatus::ok));
  }
  CHECK(rig.readings[1].distance_mm == Approx(rig.plant.distance_mm[1]).margin(0.3));
}

TEST_CASE("a wrong ID is reported at init and - for a swapped part - within one period") {
  SECTION("at init") {
    Rig rig;
    rig.board.sensor(4).set_faults({.wrong_id = true});
    const auto statuses = rig.sensors.init();
    CHECK(statuses[4] == SensorStatus::wrong_id);
    CHECK(statuses[0] == SensorStatus::ok);
    CHECK_FALSE(rig.board.sensor(4).powered_on());  // never configured
  }
  SECTION("while running") {
    Rig rig;
    settle(rig);
    rig.board.sensor(4).set_faults({.wrong_id = true});
    wiggle(rig, 0);
    rig.step();
    CHECK(rig.readings[4].status == SensorStatus::wrong_id);
    rig.step();
    CHECK(rig.readings[4].status == SensorStatus::wrong_id);
  }
}

TEST_CASE("a sensor reset (configuration lost) is reported config_mismatch and reconfigured") {
  Rig rig;
  settle(rig);
  // Power glitch on sensor 2 only: swap in the part and back, which powers it up twice.
  rig.board.sensor(2).set_faults({.wrong_id = true});
  rig.board.sensor(2).set_faults({});
  CHECK_FALSE(rig.board.sensor(2).powered_on());
  wiggle(rig, 0);
  rig.step();
  CHECK(rig.readings[2].status == SensorStatus::config_mismatch);
  CHECK(rig.board.sensor(2).powered_on());  // re-initialised in the same period
  int k = 1;
  for (int good = 1; good <= 3; ++good) {
    wiggle(rig, k++);
    rig.step();
  }
  CHECK(rig.readings[2].status == SensorStatus::ok);
}

TEST_CASE("count saturation is reported saturated with the counts at full scale") {
  Rig rig;
  settle(rig);
  rig.board.sensor(0).set_faults({.saturated = true});
  wiggle(rig, 0);
  rig.step();  // the advance after the fault makes the saturated sample
  wiggle(rig, 1);
  rig.step();
  CHECK(rig.readings[0].status == SensorStatus::saturated);
  CHECK(rig.readings[0].counts == 65535);
  rig.board.sensor(0).set_faults({});
  int k = 2;
  for (int good = 0; good < 4; ++good) {
    wiggle(rig, k++);
    rig.step();
  }
  CHECK(rig.readings[0].status == SensorStatus::ok);
}

TEST_CASE("a dead mux is reported mux_error for every sensor behind it") {
  Rig rig;
  settle(rig);
  rig.board.i2c("/dev/i2c-1").inject_nack(1000);
  rig.step();
  for (const RangeReading& r : rig.readings) CHECK(r.status == SensorStatus::mux_error);
}

TEST_CASE("status() names every sensor and its counters") {
  Rig rig;
  settle(rig);
  const std::string text = rig.sensors.status();
  CHECK(text.find("hcs1 (/dev/i2c-1 mux 0x70 ch 0): ok") != std::string::npos);
  CHECK(text.find("hcs5") != std::string::npos);
  CHECK(text.find("tca9548a 0x70") != std::string::npos);
}

TEST_CASE("a sensor driver built directly refuses a configuration its hot path cannot run") {
  sim::SimI2cBus bus;
  tca9548a::MuxBus shared;
  tca9548a::Tca9548a mux(bus, 0x70, shared);
  vcnl4040::SensorConfig config = board_sensor_configs()[0];  // behind mux 0x70 channel 0
  CHECK_NOTHROW(vcnl4040::Vcnl4040(config, bus, &mux));
  // Without its mux driver it would read whichever channel happens to be connected.
  CHECK_THROWS_AS(vcnl4040::Vcnl4040(config, bus, nullptr), std::invalid_argument);
  vcnl4040::SensorConfig direct = config;
  direct.mux.reset();
  CHECK_NOTHROW(vcnl4040::Vcnl4040(direct, bus, nullptr));
  CHECK_THROWS_AS(vcnl4040::Vcnl4040(direct, bus, &mux), std::invalid_argument);  // no channel to select
  direct.calibration.clear();  // distance_mm() would read an empty table
  CHECK_THROWS_WITH(vcnl4040::Vcnl4040(direct, bus, nullptr),
                    Catch::Contains("calibration needs at least 2 points"));
}
