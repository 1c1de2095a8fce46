// VCNL4040 register words checked bit by bit against board.md / datasheet 84274, the init table,
// and the calibration table's validation and interpolation.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "drivers/vcnl4040/config.hpp"
#include "drivers/vcnl4040/registers.hpp"

using namespace rispa::drivers::vcnl4040;

TEST_CASE("register addresses and the ID") {
  CHECK(kAddress == 0x60);
  CHECK(kDeviceId == 0x0186);
  CHECK(reg::kPsConf12 == 0x03);
  CHECK(reg::kPsConf3Ms == 0x04);
  CHECK(reg::kPsCanc == 0x05);
  CHECK(reg::kPsThdl == 0x06);
  CHECK(reg::kPsThdh == 0x07);
  CHECK(reg::kPsData == 0x08);
  CHECK(reg::kIntFlag == 0x0B);
  CHECK(reg::kId == 0x0C);
}

TEST_CASE(
    "PS_CONF1 (low byte): duty 7:6 - persistence 5:4 - IT 3:1 - PS_SD 0; PS_CONF2 (high): PS_HD bit 3") {
  PsConf12 c;
  c.shutdown = true;
  CHECK(encode(c) == 0x0001);  // the power-up default
  c.shutdown = false;
  c.duty = Duty::d1_320;
  CHECK(encode(c) == 0x00C0);
  c = {};
  c.shutdown = false;
  c.persistence = Persistence::p4;
  CHECK(encode(c) == 0x0030);
  c.persistence = Persistence::p1;
  c.integration_time = IntegrationTime::t8;
  CHECK(encode(c) == 0x000E);
  c.integration_time = IntegrationTime::t3;
  CHECK(encode(c) == 0x0008);
  c.integration_time = IntegrationTime::t1_5;
  CHECK(encode(c) == 0x0002);
  c.integration_time = IntegrationTime::t1;
  c.output_16bit = true;
  CHECK(encode(c) == 0x0800);  // high byte 0x08 = PS_CONF2 bit 3

  const PsConf12 all{Duty::d1_160, Persistence::p3, IntegrationTime::t2_5, false, true};
  const std::uint16_t w = encode(all);
  CHECK((w & 0xFF) == ((2 << 6) | (2 << 4) | (3 << 1)));
  CHECK((w >> 8) == 0x08);
  const PsConf12 back = decode_ps_conf12(w);
  CHECK(back.duty == Duty::d1_160);
  CHECK(back.persistence == Persistence::p3);
  CHECK(back.integration_time == IntegrationTime::t2_5);
  CHECK_FALSE(back.shutdown);
  CHECK(back.output_16bit);
}

TEST_CASE(
    "PS_CONF3 (low byte): multi-pulse 6:5 - smart persistence 4 - active force 3; PS_MS (high): LED current "
    "2:0") {
  PsConf3Ms c;
  CHECK(encode(c) == 0x0000);
  c.multi_pulse = MultiPulse::p8;
  CHECK(encode(c) == 0x0060);
  c.multi_pulse = MultiPulse::p2;
  CHECK(encode(c) == 0x0020);
  c = {};
  c.smart_persistence = true;
  CHECK(encode(c) == 0x0010);
  c = {};
  c.active_force = true;
  CHECK(encode(c) == 0x0008);
  c = {};
  c.led_current = LedCurrent::ma200;
  CHECK(encode(c) == 0x0700);
  c.led_current = LedCurrent::ma100;
  CHECK(encode(c) == 0x0200);
  const PsConf3Ms back = decode_ps_conf3_ms(0x0570);
  CHECK(back.multi_pulse == MultiPulse::p8);
  CHECK(back.smart_persistence);
  CHECK(back.led_current == LedCurrent::ma160);
}

TEST_CASE("physical values of the fields") {
  CHECK(integration_time_factor(IntegrationTime::t8) == 8.0);
  CHECK(integration_time_factor(IntegrationTime::t3_5) == 3.5);
  CHECK(led_current_ma(LedCurrent::ma120) == 120.0);
  CHECK(pulse_count(MultiPulse::p4) == 4);
  CHECK(duty_divisor(Duty::d1_320) == 320);
  CHECK(sample_period_ms(IntegrationTime::t1, Duty::d1_40) == Approx(5.0));
  CHECK(sample_period_ms(IntegrationTime::t8, Duty::d1_40) == Approx(40.0));  // board.md: 8T only ~25 Hz
  CHECK(gain_vs_reference(IntegrationTime::t2, LedCurrent::ma100, MultiPulse::p2) == Approx(8.0));
  CHECK(full_scale_counts(false) == 4095);
  CHECK(full_scale_counts(true) == 65535);
}

TEST_CASE("init table: every configuration register whole - sensor switched on last") {
  SensorConfig config;
  config.integration_time = IntegrationTime::t3;
  config.duty = Duty::d1_80;
  config.persistence = Persistence::p2;
  config.led_current = LedCurrent::ma140;
  config.multi_pulse = MultiPulse::p4;
  config.output_16bit = true;
  const auto table = init_table(config);
  REQUIRE(table.size() == 8);
  CHECK(table[0].reg == reg::kAlsConf);
  CHECK(table[0].value == 0x0001);  // ALS stays shut down
  CHECK(table[1].reg == reg::kAlsThdh);
  CHECK(table[2].reg == reg::kAlsThdl);
  CHECK(table[3].reg == reg::kPsConf3Ms);
  CHECK(table[3].value == ((4 << 8) | (2 << 5)));
  CHECK(table[4].reg == reg::kPsCanc);
  CHECK(table[4].value == 0);
  CHECK(table[5].reg == reg::kPsThdl);
  CHECK(table[6].reg == reg::kPsThdh);
  CHECK(table[7].reg == reg::kPsConf12);
  // duty 1/80 = 01, pers 2 = 01, IT 3T = 100, PS_SD = 0; PS_HD set.
  CHECK(table[7].value == ((1 << 6) | (1 << 4) | (4 << 1) | 0x0800));
  CHECK((table[7].value & kPsSd) == 0);
}

TEST_CASE("calibration validation names the sensor and the point") {
  CHECK_FALSE(validate_calibration("hcs1", std::vector<CalibrationPoint>{{4000, 2}, {2000, 5}, {500, 20}}));
  const auto too_short = validate_calibration("hcs1", std::vector<CalibrationPoint>{{4000, 2}});
  REQUIRE(too_short);
  CHECK(too_short->find("hcs1") != std::string::npos);

  const auto rising =
      validate_calibration("hcs3", std::vector<CalibrationPoint>{{4000, 2}, {2000, 5}, {2500, 8}});
  REQUIRE(rising);
  CHECK(rising->find("hcs3") != std::string::npos);
  CHECK(rising->find("point 2") != std::string::npos);
  CHECK(rising->find("counts must fall") != std::string::npos);

  const auto distance = validate_calibration("hcs2", std::vector<CalibrationPoint>{{4000, 2}, {2000, 2}});
  REQUIRE(distance);
  CHECK(distance->find("point 1") != std::string::npos);
  CHECK(distance->find("distance must grow") != std::string::npos);

  const auto nan = validate_calibration("hcs4", std::vector<CalibrationPoint>{{4000, 2}, {std::nan(""), 3}});
  REQUIRE(nan);
  CHECK(nan->find("point 1") != std::string::npos);
}

TEST_CASE("sensor set validation: mux ranges - duplicates - direct sensors alone on their bus") {
  SensorConfig a;
  a.calibration = {{4000, 2}, {500, 20}};
  a.mux = MuxChannel{0x70, 0};
  SensorConfig b = a;
  b.name = "hcs2";
  b.mux = MuxChannel{0x70, 1};
  CHECK_FALSE(validate(std::vector<SensorConfig>{a, b}));

  b.mux = MuxChannel{0x70, 0};
  CHECK(validate(std::vector<SensorConfig>{a, b}));  // same channel
  b.mux = MuxChannel{0x78, 1};
  CHECK(validate(std::vector<SensorConfig>{a, b}));  // not a TCA9548A address
  b.mux = MuxChannel{0x70, 8};
  CHECK(validate(std::vector<SensorConfig>{a, b}));
  b.mux.reset();
  const auto clash = validate(std::vector<SensorConfig>{a, b});
  REQUIRE(clash);
  CHECK(clash->find("hcs2") != std::string::npos);
  b.bus_path = "/dev/i2c-3";
  CHECK_FALSE(validate(std::vector<SensorConfig>{a, b}));  // a direct sensor on its own bus
  b.name = a.name;
  CHECK(validate(std::vector<SensorConfig>{a, b}));  // duplicate name
  CHECK(validate(std::vector<SensorConfig>{}));
}

TEST_CASE("counts -> mm: piecewise linear - clamped at both ends") {
  const Calibration cal({{4000, 2}, {2000, 5}, {500, 20}});
  CHECK(cal.distance_mm(5000) == 2.0);
  CHECK(cal.distance_mm(4000) == 2.0);
  CHECK(cal.distance_mm(3000) == Approx(3.5));
  CHECK(cal.distance_mm(2000) == Approx(5.0));
  CHECK(cal.distance_mm(1250) == Approx(12.5));
  CHECK(cal.distance_mm(500) == 20.0);
  CHECK(cal.distance_mm(0) == 20.0);
}

TEST_CASE("counts -> mm: the binary search agrees with a scan of the table, at every point and between") {
  // 1000 points, counts falling as the sensor's curve does; the scan is the definition of the lookup.
  std::vector<CalibrationPoint> points;
  for (int k = 0; k < 1000; ++k) {
    const double d_mm = 0.025 * k;
    points.push_back({1.5e6 / ((d_mm + 5.0) * (d_mm + 5.0)), d_mm});
  }
  const Calibration cal(points);
  const auto scanned = [&](double counts) {
    if (counts >= points.front().counts) return points.front().distance_mm;
    if (counts <= points.back().counts) return points.back().distance_mm;
    std::size_t i = 1;
    while (points[i].counts > counts) ++i;
    const double t = (points[i - 1].counts - counts) / (points[i - 1].counts - points[i].counts);
    return points[i - 1].distance_mm + t * (points[i].distance_mm - points[i - 1].distance_mm);
  };
  for (std::size_t k = 0; k < points.size(); ++k) {
    CHECK(cal.distance_mm(points[k].counts) == scanned(points[k].counts));
    if (k + 1 < points.size()) {
      const double between = 0.5 * (points[k].counts + points[k + 1].counts);
      CHECK(cal.distance_mm(between) == scanned(between));
    }
  }
}

TEST_CASE("calibration validation bounds the table's size") {
  std::vector<CalibrationPoint> points;
  for (std::size_t k = 0; k <= kMaxCalibrationPoints; ++k) {
    points.push_back({60000.0 - static_cast<double>(k), static_cast<double>(k) * 0.025});
  }
  const auto too_long = validate_calibration("hcs1", points);
  REQUIRE(too_long);
  CHECK(too_long->find("1001 points, more than 1000") != std::string::npos);
  points.pop_back();
  CHECK_FALSE(validate_calibration("hcs1", points));
}
