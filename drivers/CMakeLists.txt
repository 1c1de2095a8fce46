# rispa_drivers: HAL interfaces, pure codecs, the device drivers and the Linux backends.
# rispa_drivers_sim: register-level mock devices (I2C bus + TCA9548A + VCNL4040, CAN bus + valve
# node, GPIO lines), linked into rispad for run-sim and into the tests.
# Headers are included as "drivers/<part>/<file>.hpp".
add_library(rispa_drivers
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
)
add_library(rispa::drivers ALIAS rispa_drivers)
target_include_directories(rispa_drivers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rispa_drivers PRIVATE rispa_i2c PkgConfig::GPIOD Threads::Threads rispa_warnings)

add_library(rispa_drivers_sim
  sim/sim_vcnl4040.cpp
  sim/sim_i2c_bus.cpp
  sim/sim_valve_node.cpp
  sim/sim_can_bus.cpp
  sim/sim_gpio_line.cpp
  sim/sim_board.cpp
)
add_library(rispa::drivers_sim ALIAS rispa_drivers_sim)
target_link_libraries(rispa_drivers_sim PUBLIC rispa_drivers PRIVATE rispa_warnings)
