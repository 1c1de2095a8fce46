# Kernel-in-the-loop checks: the Linux SocketCAN and i2c-dev backends against Debian's kernel
# (vcan, i2c-stub) booted under qemu by scripts/kernel-test. kernel_checks runs inside the guest,
# one process per TEST_CASE; valve_node_peer plays the CAN valve node there.
add_executable(kernel_checks guest_i2c_checks.cpp guest_can_checks.cpp)
target_link_libraries(kernel_checks PRIVATE rispa_catch_main rispa::drivers rispa_warnings)

add_executable(valve_node_peer valve_node_peer.cpp)
target_link_libraries(valve_node_peer PRIVATE rispa_warnings)

# Label kernel, one ctest entry for the whole boot (10-20 s under software emulation).
# Skipped (exit 4) with the reason where qemu, busybox-static or the kernel package are missing
# and the package registry cannot be reached.
add_test(NAME "kernel:linux backends under qemu (vcan0, i2c-stub)"
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/kernel-test --checks $<TARGET_FILE:kernel_checks>
          --peer $<TARGET_FILE:valve_node_peer>)
set_tests_properties("kernel:linux backends under qemu (vcan0, i2c-stub)" PROPERTIES
  LABELS kernel SKIP_RETURN_CODE 4 TIMEOUT 180)
