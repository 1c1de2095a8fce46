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
  LIBS rispa::drivers_sim)

# Its own executable: it replaces the global operator new to count allocations.
rispa_add_test(NAME drivers_allocation_tests LABEL drivers
  SOURCES test_hot_path_allocation.cpp
  LIBS rispa::drivers_sim)

# Label kernel: the Linux-backend tests inside Debian's kernel under qemu (vcan0, i2c-stub);
# skipped where qemu-system-x86, linux-image-amd64 or busybox-static are missing. About 10 s.
add_test(NAME "kernel:linux backends under qemu with vcan0 and i2c-stub"
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/kernel/run_in_qemu.sh $<TARGET_FILE:drivers_tests>)
set_tests_properties("kernel:linux backends under qemu with vcan0 and i2c-stub" PROPERTIES
  LABELS kernel SKIP_RETURN_CODE 4 TIMEOUT 150)
