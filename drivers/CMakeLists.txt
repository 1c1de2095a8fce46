# rispa_drivers: HAL interfaces, pure codecs, the device drivers and the Linux backends.
# rispa_drivers_sim: register-level mock devices (I2C bus + TCA9548A + VCNL4040, CAN bus + valve
# node, GPIO lines), linked into rispad for run-sim and into the tests.
# Headers are included as "drivers/<part>/<file>.hpp".
rispa_add_library(drivers
  SOURCES
    hal/status.cpp
    budget/bus_budget.cpp
    tca9548a/tca9548a.cpp
    vcnl4040/config.cpp
    vcnl4040/vcnl4040.cpp
    vcnl4040/vcnl4040_array.cpp
    valve_node/config.cpp
    valve_node/protocol.cpp
    valve_node/valve_node.cpp
    gpio/config.cpp
    gpio/board_lines.cpp
    linux/linux_i2c_bus.cpp
    linux/linux_can_socket.cpp
    linux/linux_can_monitor.cpp
    linux/linux_gpio_line.cpp
  INCLUDE_DIR ${PROJECT_SOURCE_DIR}
  PRIVATE rispa_i2c PkgConfig::GPIOD Threads::Threads)

rispa_add_library(drivers_sim
  SOURCES
    sim/sim_vcnl4040.cpp
    sim/sim_i2c_bus.cpp
    sim/sim_valve_node.cpp
    sim/sim_can_bus.cpp
    sim/sim_gpio_line.cpp
    sim/sim_board.cpp
  PUBLIC rispa_drivers)
