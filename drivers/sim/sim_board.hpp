#pragma once
// The whole simulated board for run-sim and the tests: I2C buses with muxes and sensors laid out
// as the sensor configuration says, the CAN bus with the valve node, and the three GPIO lines.
// The firmware builds its real drivers over these transports (bus_provider(), can(), the lines)
// and, once per period after writing set-points, calls advance_to(t) with the period's end time:
// virtual time for as-fast-as-possible runs, CLOCK_MONOTONIC since start for real time.
//
//   SimBoard board(sensor_configs, node_sim_config, plant_port);
//   vcnl4040::Vcnl4040Array sensors(sensor_configs, board.bus_provider());
//   valve_node::ValveNode valves(node_config, board.can());
//   gpio::BoardLines lines(board.valve_enable(), board.estop(), &board.status_led());
//   loop: sensors.read(...); valves.poll(t); ... valves.write_setpoints(p, t); board.advance_to(t + period);
//
// Faults: board.sensor(i).set_faults(...), board.i2c(path).inject_nack(n), board.can().set_bus_off(true),
// board.node().set_heartbeat_lost(true) / raise_emcy(code, reg) / set_stuck_open(ch, true),
// board.can().inject_enobufs(n), board.estop().drive(true), board.i2c(path).set_mux_failed(address, true),
// board.can().set_error_passive(true), board.node().reset(), board.valve_enable().set_failed(true).
#include <chrono>
#include <cstddef>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "drivers/sim/plant_port.hpp"
#include "drivers/sim/sim_can_bus.hpp"
#include "drivers/sim/sim_gpio_line.hpp"
#include "drivers/sim/sim_i2c_bus.hpp"
#include "drivers/sim/sim_valve_node.hpp"
#include "drivers/sim/sim_vcnl4040.hpp"
#include "drivers/vcnl4040/config.hpp"
#include "drivers/vcnl4040/vcnl4040_array.hpp"

namespace rispa::drivers::sim {

class SimBoard {
 public:
  // Sensor i reads plant channel i. The plant must outlive the board.
  SimBoard(std::span<const vcnl4040::SensorConfig> sensors, const ValveNodeSimConfig& node, PlantPort& plant);
  SimBoard(const SimBoard&) = delete;
  SimBoard& operator=(const SimBoard&) = delete;
  SimBoard(SimBoard&&) = delete;
  SimBoard& operator=(SimBoard&&) = delete;
  ~SimBoard() = default;

  // valve_enable gates the regulators' power; then every device catches up to `now`.
  void advance_to(std::chrono::nanoseconds now) noexcept;

  [[nodiscard]] vcnl4040::Vcnl4040Array::BusProvider bus_provider();
  [[nodiscard]] SimI2cBus& i2c(const std::string& bus_path);
  [[nodiscard]] SimVcnl4040& sensor(std::size_t index) { return *sensors_.at(index); }
  [[nodiscard]] SimCanBus& can() noexcept { return can_; }
  [[nodiscard]] SimValveNode& node() noexcept { return node_; }
  [[nodiscard]] SimGpioLine& valve_enable() noexcept { return valve_enable_; }
  [[nodiscard]] SimGpioLine& estop() noexcept { return estop_; }
  [[nodiscard]] SimGpioLine& status_led() noexcept { return status_led_; }

 private:
  PlantPort* plant_;
  std::map<std::string, std::unique_ptr<SimI2cBus>> buses_;
  std::vector<SimVcnl4040*> sensors_;
  SimValveNode node_;
  SimCanBus can_;
  SimGpioLine valve_enable_{false};
  SimGpioLine estop_{false};
  SimGpioLine status_led_{false};
};

}  // namespace rispa::drivers::sim
