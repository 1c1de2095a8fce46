#pragma once
// rispad's control loop on the simulated plant, with its three GPIO lines on the gpio-sim chip: the
// lines are opened by LinuxTransports exactly as on the board, the sensors and the valve node are
// the simulated rig's. The loop is stepped one period at a time on a virtual clock (SimRig).
#include <catch2/catch.hpp>
#include <memory>
#include <string>

#include "../../firmware/daemon/sim_rig.hpp"
#include "guest_environment.hpp"
#include "rispa/daemon/configuration.hpp"
#include "rispa/daemon/device_hardware.hpp"
#include "rispa/daemon/linux_transports.hpp"
#include "rispa/daemon/sim_transports.hpp"

namespace rispa::kernel_checks {

// config/sim.toml's [gpio] lines; the guest's gpio-sim chip has kSimLineCount lines named after them.
constexpr unsigned kValveEnableLine = 17;
constexpr unsigned kStatusLine = 22;
constexpr unsigned kEstopLine = 27;
constexpr unsigned kSimLineCount = 32;

inline daemon::Configuration gpio_configuration() {
  auto configuration =
      daemon::load_configuration(env_or("RISPA_CONFIG", RISPA_SOURCE_DIR "/config/sim.toml"));
  configuration.daemon.gpio.chip = gpio_chip();
  const auto& gpio = configuration.daemon.gpio;
  REQUIRE(gpio.valve_enable.offset == kValveEnableLine);
  REQUIRE(gpio.estop.offset == kEstopLine);
  REQUIRE(gpio.status_led);
  REQUIRE(gpio.status_led->offset == kStatusLine);
  return configuration;
}

// valve_enable to the real line and to the simulated rig's, whose valve node powers its outputs
// from it (the plant would otherwise see the regulators unpowered); read back from the real line.
class TeeGpioLine final : public drivers::GpioLine {
 public:
  TeeGpioLine(drivers::GpioLine& real, drivers::GpioLine& simulated) noexcept
      : real_(real), sim_(simulated) {}
  drivers::IoStatus set_value(bool active) noexcept override {
    (void)sim_.set_value(active);
    return real_.set_value(active);
  }
  drivers::IoResult<bool> get_value() noexcept override { return real_.get_value(); }
  drivers::IoResult<std::uint32_t> drain_edge_events() noexcept override { return real_.drain_edge_events(); }

 private:
  drivers::GpioLine& real_;
  drivers::GpioLine& sim_;
};

class GpioSimTransports final : public daemon::Transports {
 public:
  explicit GpioSimTransports(const daemon::Configuration& configuration)
      : sim_(configuration),
        linux_(configuration),
        valve_enable_(linux_.valve_enable(), sim_.valve_enable()) {}
  drivers::vcnl4040::Vcnl4040Array::BusProvider bus_provider() override { return sim_.bus_provider(); }
  drivers::CanSocket& can() override { return sim_.can(); }
  drivers::CanBusMonitor& can_monitor() override { return sim_.can_monitor(); }
  drivers::GpioLine& valve_enable() override { return valve_enable_; }
  drivers::GpioLine& estop() override { return linux_.estop(); }
  drivers::GpioLine* status_led() override { return linux_.status_led(); }
  void advance(std::chrono::nanoseconds now, std::chrono::nanoseconds period) noexcept override {
    sim_.advance(now, period);
  }
  void begin_period() noexcept override { sim_.begin_period(); }

 private:
  daemon::SimTransports sim_;
  daemon::LinuxTransports linux_;
  TeeGpioLine valve_enable_;
};

// The simulated rig (SimRig) with GpioSimTransports: its program, armed once the self-test passes, and
// every device's initialisation must succeed; the loop is finished (valves vented) when the rig goes.
class GpioSimRig final : public testing::SimRig {
 public:
  explicit GpioSimRig(const std::string& program_json)
      : SimRig(from_json(program_json), {}, true, {}, gpio_configuration(),
               [](const daemon::Configuration& configuration) {
                 return std::make_unique<GpioSimTransports>(configuration);
               }) {
    REQUIRE(initialise_problems().empty());
  }
  ~GpioSimRig() { loop().finish(clock().now_ns()); }
  GpioSimRig(const GpioSimRig&) = delete;
  GpioSimRig& operator=(const GpioSimRig&) = delete;
  GpioSimRig(GpioSimRig&&) = delete;
  GpioSimRig& operator=(GpioSimRig&&) = delete;
};

}  // namespace rispa::kernel_checks
