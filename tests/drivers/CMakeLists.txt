# Tests for drivers/: pure codecs everywhere, the real drivers against the mock devices, and the
# Linux backends where the machine has the device (skipped otherwise).
rispa_add_test(NAME drivers_tests LABEL drivers
  SOURCES
    test_status.cpp
    test_vcnl4040_registers.cpp
    test_valve_protocol.cpp
    test_bus_budget.cpp
    test_sim_devices.cpp
    test_sensor_array_sim.cpp
    test_valve_node_sim.cpp
    test_gpio_lines.cpp
    test_linux_backends.cpp
    test_can_diagnostics.cpp
  LIBS rispa::drivers_sim)

# Its own executable: it replaces the global operator new to count allocations.
rispa_add_test(NAME drivers_allocation_tests LABEL drivers
  SOURCES test_hot_path_allocation.cpp
  LIBS rispa::drivers_sim)

add_subdirectory(kernel)
