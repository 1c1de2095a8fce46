# Kernel-in-the-loop checks: the Linux SocketCAN, i2c-dev and libgpiod backends against Debian's
# kernel (vcan, i2c-stub, and gpio-sim built out of tree by gpio_sim/build-gpio-sim) booted under
# qemu by scripts/kernel-test. kernel_checks runs inside the guest, one process per TEST_CASE;
# valve_node_peer plays the CAN valve node there. The GPIO checks include rispad's control loop on
# the simulated plant with its lines on gpio-sim (config/sim.toml, copied into the guest).
add_executable(kernel_checks guest_i2c_checks.cpp guest_can_checks.cpp guest_gpio_checks.cpp
               guest_daemon_gpio_checks.cpp)
target_link_libraries(kernel_checks PRIVATE rispa_catch_main rispa::drivers rispa::daemon rispa_warnings)
target_compile_definitions(kernel_checks PRIVATE RISPA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(valve_node_peer valve_node_peer.cpp)
target_link_libraries(valve_node_peer PRIVATE rispa_warnings)

# Label kernel, one ctest entry for the whole boot (10-20 s under software emulation).
# Skipped (exit 4) with the reason where qemu, busybox-static or the kernel package are missing
# and the package registry cannot be reached.
if(CMAKE_CROSSCOMPILING)
  # The guest is Debian's amd64 kernel under qemu-system-x86_64: the cross-built programs cannot run there.
  # The entry stays, reporting itself skipped with the reason, so that the suites count the same entries.
  set(rispa_kernel_test_command sh -c "echo 'SKIPPED: the kernel-in-the-loop guest is amd64 and these \
programs are ${CMAKE_SYSTEM_PROCESSOR} (cross build): run it from the native build' && exit 4")
else()
  set(rispa_kernel_test_command ${PROJECT_SOURCE_DIR}/scripts/kernel-test --checks $<TARGET_FILE:kernel_checks>
      --peer $<TARGET_FILE:valve_node_peer>)
endif()
add_test(NAME "kernel:linux backends under qemu (vcan0, i2c-stub, gpio-sim)" COMMAND ${rispa_kernel_test_command})
# COST: 15-35 s (normal, ASan+UBSan), so ctest -j starts it among the first (tests/long_tests.cmake).
set_tests_properties("kernel:linux backends under qemu (vcan0, i2c-stub, gpio-sim)" PROPERTIES
  LABELS kernel SKIP_RETURN_CODE 4 TIMEOUT 180 COST 35)
