# Commissioning (issue 15, part 1): per-HCS plant and model, configuration includes, the sensor
# calibration's fit, and `rispactl calibrate sensors` against simulated rigs drawn at random.
rispa_add_test(NAME commissioning_tests LABEL firmware
  SOURCES test_per_hcs.cpp test_includes.cpp test_sensor_fit.cpp test_identify_rig.cpp
  LIBS rispa_daemon rispa_commissioning rispa::control)
target_include_directories(commissioning_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)

rispa_add_test(NAME commissioning_process_tests LABEL firmware
  SOURCES test_calibrate_sensors.cpp test_identify.cpp
  LIBS rispa_daemon rispa::service)
target_include_directories(commissioning_process_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests
  ${PROJECT_SOURCE_DIR}/tests/firmware/daemon)
add_dependencies(commissioning_process_tests rispad rispactl)
target_compile_definitions(commissioning_process_tests PRIVATE RISPAD_PATH="$<TARGET_FILE:rispad>"
  RISPACTL_PATH="$<TARGET_FILE:rispactl>")
