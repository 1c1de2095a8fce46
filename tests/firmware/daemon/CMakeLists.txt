# Tests of rispad (config, loop, state machine, faults, end to end). The end-to-end tests run the
# rispad binary in virtual time against the simulated plant.
rispa_add_test(NAME daemon_unit_tests LABEL firmware
  SOURCES test_state_machine.cpp test_envelope_guard.cpp test_output_shaper.cpp test_program_request.cpp
          test_program_bounds.cpp test_mailbox.cpp test_inject_command.cpp test_metrics_fixture.cpp
          test_protocol_file.cpp test_driver_sections.cpp test_saturation_monitor.cpp test_subscriptions.cpp
  LIBS rispa_daemon)

rispa_add_test(NAME daemon_e2e_tests LABEL firmware
  SOURCES test_check_config.cpp test_check_rt.cpp test_end_to_end.cpp test_long_trajectory.cpp test_socket_directory.cpp
          test_stroke_rule.cpp test_telemetry_file.cpp test_stroke_end.cpp test_config_override.cpp
  LIBS rispa_daemon)
add_dependencies(daemon_e2e_tests rispad)
target_compile_definitions(daemon_e2e_tests PRIVATE RISPAD_PATH="$<TARGET_FILE:rispad>")

rispa_add_test(NAME daemon_loop_tests LABEL firmware
  SOURCES test_faults.cpp test_programs.cpp test_sim_calibration.cpp test_safety_hooks.cpp test_signals.cpp
          test_plan_stream.cpp test_exec_time.cpp
  LIBS rispa_daemon)

# Its own executable: the allocation counter replaces the global operator new.
rispa_add_test(NAME daemon_alloc_tests LABEL firmware
  SOURCES test_allocations.cpp
  LIBS rispa_daemon rispa_alloc_counter)

rispa_add_test(NAME daemon_process_tests LABEL firmware
  SOURCES test_systemd.cpp test_command_socket.cpp test_rispad_signals.cpp test_telemetry_loss.cpp test_inject.cpp
          test_churn.cpp test_protocols.cpp test_soak.cpp test_documented_commands.cpp test_stroke_rispactl.cpp
          test_subscribe_socket.cpp test_control_thread_policy.cpp
  LIBS rispa_daemon rispa_notify_listener)
add_dependencies(daemon_process_tests rispad rispactl)
target_compile_definitions(daemon_process_tests PRIVATE RISPAD_PATH="$<TARGET_FILE:rispad>"
  RISPACTL_PATH="$<TARGET_FILE:rispactl>")
