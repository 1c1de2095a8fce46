# Tests of rispad (config, loop, state machine, faults, end to end).
rispa_add_test(NAME daemon_unit_tests LABEL firmware
  SOURCES test_state_machine.cpp test_envelope_guard.cpp test_output_shaper.cpp
  LIBS rispa_daemon)
