#pragma once
// VCNL4040 register map and field encoding (Vishay datasheet 84274; drivers/README.md, "Sensors").
// Every register is a 16-bit word, low byte first on the wire (SMBus word data); two 8-bit
// "registers" share one command code: 0x03 = PS_CONF1 (low) | PS_CONF2 (high),
// 0x04 = PS_CONF3 (low) | PS_MS (high). Registers are always written whole.
#include <array>
#include <cstdint>

namespace rispa::drivers::vcnl4040 {

inline constexpr std::uint8_t kAddress = 0x60;
inline constexpr std::uint16_t kDeviceId = 0x0186;

namespace reg {
inline constexpr std::uint8_t kAlsConf = 0x00;
inline constexpr std::uint8_t kAlsThdh = 0x01;
inline constexpr std::uint8_t kAlsThdl = 0x02;
inline constexpr std::uint8_t kPsConf12 = 0x03;
inline constexpr std::uint8_t kPsConf3Ms = 0x04;
inline constexpr std::uint8_t kPsCanc = 0x05;
inline constexpr std::uint8_t kPsThdl = 0x06;
inline constexpr std::uint8_t kPsThdh = 0x07;
inline constexpr std::uint8_t kPsData = 0x08;
inline constexpr std::uint8_t kAlsData = 0x09;
inline constexpr std::uint8_t kWhiteData = 0x0A;
inline constexpr std::uint8_t kIntFlag = 0x0B;
inline constexpr std::uint8_t kId = 0x0C;
}  // namespace reg

// The configuration fields: each enum's enumerators are the field's codes in order from 0, as the
// datasheet's register tables list them.
// PS_CONF1 [7:6]: IRED on/off duty ratio.
enum class Duty : std::uint8_t { d1_40, d1_80, d1_160, d1_320 };
// PS_CONF1 [5:4]: interrupt persistence (1..4 samples).
enum class Persistence : std::uint8_t { p1, p2, p3, p4 };
// PS_CONF1 [3:1]: integration time in units of T.
enum class IntegrationTime : std::uint8_t { t1, t1_5, t2, t2_5, t3, t3_5, t4, t8 };
// PS_CONF3 [6:5]: pulses per measurement.
enum class MultiPulse : std::uint8_t { p1, p2, p4, p8 };
// PS_MS [2:0]: LED current.
enum class LedCurrent : std::uint8_t { ma50, ma75, ma100, ma120, ma140, ma160, ma180, ma200 };

// PS_CONF1 / PS_CONF2 / PS_CONF3 / PS_MS bits.
inline constexpr std::uint16_t kPsSd = 1U << 0;           // PS_CONF1 bit 0: 1 = shut down (power-up default)
inline constexpr std::uint16_t kPsHd = 1U << (8 + 3);     // PS_CONF2 bit 3: 16-bit output
inline constexpr std::uint16_t kPsSmartPers = 1U << 4;    // PS_CONF3 bit 4
inline constexpr std::uint16_t kPsActiveForce = 1U << 3;  // PS_CONF3 bit 3
inline constexpr std::uint16_t kPsTrigger = 1U << 2;      // PS_CONF3 bit 2
inline constexpr std::uint16_t kAlsSd = 1U << 0;          // ALS_CONF bit 0: 1 = ALS shut down

// Field values of a decoded PS_CONF1/2 word.
struct PsConf12 {
  Duty duty = Duty::d1_40;
  Persistence persistence = Persistence::p1;
  IntegrationTime integration_time = IntegrationTime::t1;
  bool shutdown = true;
  bool output_16bit = false;
};

struct PsConf3Ms {
  MultiPulse multi_pulse = MultiPulse::p1;
  bool smart_persistence = false;
  bool active_force = false;
  LedCurrent led_current = LedCurrent::ma50;
};

[[nodiscard]] constexpr std::uint16_t encode(const PsConf12& c) noexcept {
  return static_cast<std::uint16_t>((static_cast<unsigned>(c.duty) << 6) |
                                    (static_cast<unsigned>(c.persistence) << 4) |
                                    (static_cast<unsigned>(c.integration_time) << 1) |
                                    (c.shutdown ? kPsSd : 0U) | (c.output_16bit ? kPsHd : 0U));
}

[[nodiscard]] constexpr PsConf12 decode_ps_conf12(std::uint16_t w) noexcept {
  return {static_cast<Duty>((w >> 6) & 0x3U), static_cast<Persistence>((w >> 4) & 0x3U),
          static_cast<IntegrationTime>((w >> 1) & 0x7U), (w & kPsSd) != 0, (w & kPsHd) != 0};
}

[[nodiscard]] constexpr std::uint16_t encode(const PsConf3Ms& c) noexcept {
  return static_cast<std::uint16_t>(
      (static_cast<unsigned>(c.multi_pulse) << 5) | (c.smart_persistence ? kPsSmartPers : 0U) |
      (c.active_force ? kPsActiveForce : 0U) | (static_cast<unsigned>(c.led_current) << 8));
}

[[nodiscard]] constexpr PsConf3Ms decode_ps_conf3_ms(std::uint16_t w) noexcept {
  return {static_cast<MultiPulse>((w >> 5) & 0x3U), (w & kPsSmartPers) != 0, (w & kPsActiveForce) != 0,
          static_cast<LedCurrent>((w >> 8) & 0x7U)};
}

// Physical values, for the simulated sensor and the bus-time figures.
[[nodiscard]] constexpr double integration_time_factor(IntegrationTime it) noexcept {
  constexpr std::array<double, 8> kFactors{1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 8.0};
  return kFactors[static_cast<unsigned>(it) & 0x7U];
}
[[nodiscard]] constexpr double led_current_ma(LedCurrent led) noexcept {
  constexpr std::array<double, 8> kMilliamps{50.0, 75.0, 100.0, 120.0, 140.0, 160.0, 180.0, 200.0};
  return kMilliamps[static_cast<unsigned>(led) & 0x7U];
}
[[nodiscard]] constexpr unsigned pulse_count(MultiPulse mp) noexcept {
  return 1U << static_cast<unsigned>(mp);
}
[[nodiscard]] constexpr unsigned duty_divisor(Duty d) noexcept { return 40U << static_cast<unsigned>(d); }
// Sample period in auto mode (board.md: ~5 ms per T at duty 1/40, proportional to the duty divisor).
[[nodiscard]] constexpr double sample_period_ms(IntegrationTime it, Duty d) noexcept {
  return 5.0 * integration_time_factor(it) * duty_divisor(d) / 40.0;
}
// Counts relative to the reference configuration (1T, 50 mA, 1 pulse): the signal integrates LED
// power over the integration time and the pulses.
[[nodiscard]] constexpr double gain_vs_reference(IntegrationTime it, LedCurrent led, MultiPulse mp) noexcept {
  return integration_time_factor(it) * (led_current_ma(led) / 50.0) * pulse_count(mp);
}
[[nodiscard]] constexpr std::uint16_t full_scale_counts(bool output_16bit) noexcept {
  return output_16bit ? 0xFFFF : 0x0FFF;
}

}  // namespace rispa::drivers::vcnl4040
