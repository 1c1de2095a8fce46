# bench_control: per-tick cost of the controller for five HCS (estimator + table lookup + control law), the same
# for the online closed-form solve, and the Riccati table build time (prints median and p99).
add_executable(bench_control ${CMAKE_CURRENT_LIST_DIR}/bench_control.cpp)
target_link_libraries(bench_control PRIVATE rispa::control CLI11::CLI11 nlohmann_json::nlohmann_json rispa_warnings)
add_test(NAME bench:control_smoke COMMAND bench_control --ticks 200 --builds 3)
set_tests_properties(bench:control_smoke PROPERTIES LABELS bench)
