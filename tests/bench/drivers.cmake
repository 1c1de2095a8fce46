# bench_calibration: time per VCNL4040 counts -> mm lookup for 26 to 1e6-point tables.
add_executable(bench_calibration ${CMAKE_CURRENT_LIST_DIR}/bench_calibration.cpp)
target_link_libraries(bench_calibration PRIVATE rispa::drivers CLI11::CLI11 nlohmann_json::nlohmann_json rispa_warnings)
add_test(NAME bench:calibration_smoke COMMAND bench_calibration --lookups 100 --repetitions 1)
set_tests_properties(bench:calibration_smoke PROPERTIES LABELS bench)
