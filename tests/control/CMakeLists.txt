# control/: Riccati numerics, the table, the controller, the CLI, the closed loop.
rispa_add_test(NAME control_unit_tests LABEL unit
  SOURCES test_riccati.cpp riccati_test_sizes.cpp test_table.cpp test_config.cpp test_plan_chunks.cpp
  LIBS rispa::control rispa::continuous_riccati)
# riccati_test_sizes.cpp instantiates the solvers' templates (control/src/riccati_impl.hpp) for the tests' sizes.
target_include_directories(control_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/control/src)
target_compile_definitions(control_unit_tests PRIVATE EIGEN_RUNTIME_NO_MALLOC)

rispa_add_test(NAME control_cli_tests LABEL unit
  SOURCES test_riccati_cli.cpp
  LIBS rispa::control rispa::continuous_riccati)
target_compile_definitions(control_cli_tests PRIVATE
  RISPA_DESIGN_EXE="$<TARGET_FILE:rispa-design>")
add_dependencies(control_cli_tests rispa-design)

rispa_add_test(NAME control_sim_tests LABEL sim
  SOURCES test_closed_loop.cpp
  LIBS rispa::control)
target_compile_definitions(control_sim_tests PRIVATE EIGEN_RUNTIME_NO_MALLOC)

rispa_add_test(NAME identification_tests LABEL sim
  SOURCES test_identification.cpp test_identify_cli.cpp
  LIBS rispa::identification)
target_compile_definitions(identification_tests PRIVATE RISPA_DESIGN_EXE="$<TARGET_FILE:rispa-design>")
add_dependencies(identification_tests rispa-design)
