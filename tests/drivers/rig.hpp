#pragma once
// The real drivers over the simulated board, stepped in virtual time with the firmware's order:
// read sensors -> poll the valve node -> write set-points -> advance the simulated world.
#include <array>
#include <chrono>
#include <vector>

#include "drivers/gpio/board_lines.hpp"
#include "drivers/sim/sim_board.hpp"
#include "drivers/valve_node/valve_node.hpp"
#include "drivers/vcnl4040/vcnl4040_array.hpp"
#include "fake_plant.hpp"

namespace rispa::drivers::testing {

using namespace std::chrono_literals;

struct Rig {
  static constexpr std::chrono::nanoseconds kPeriod = 20ms;

  explicit Rig(std::vector<vcnl4040::SensorConfig> sensor_configs = board_sensor_configs(),
               valve_node::ValveNodeConfig node_config = {})
      : configs(std::move(sensor_configs)),
        board(configs, sim::ValveNodeSimConfig{}, plant),
        sensors(configs, board.bus_provider()),
        valves(node_config, board.can()),
        lines(board.valve_enable(), board.estop(), &board.status_led()) {}

  // One control period; returns the link status polled at its start.
  LinkStatus step() {
    sensors.read(readings);
    const LinkStatus link = valves.poll(now);
    valves.write_setpoints(setpoints_kpa, now);
    now += kPeriod;
    board.advance_to(now);
    plant.step(std::chrono::duration<double>(kPeriod).count());
    return link;
  }
  void steps(int n) {
    for (int i = 0; i < n; ++i) step();
  }

  std::vector<vcnl4040::SensorConfig> configs;
  FakePlant plant;
  sim::SimBoard board;
  vcnl4040::Vcnl4040Array sensors;
  valve_node::ValveNode valves;
  gpio::BoardLines lines;
  std::chrono::nanoseconds now{0};
  std::array<RangeReading, kChannels> readings{};
  std::array<double, kChannels> setpoints_kpa{};
};

}  // namespace rispa::drivers::testing
