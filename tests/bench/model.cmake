# bench_plant: cost of simulating the ring at 50 Hz ticks (prints median, spread and real-time multiple).
add_executable(bench_plant ${CMAKE_CURRENT_LIST_DIR}/bench_plant.cpp)
target_link_libraries(bench_plant PRIVATE rispa::model CLI11::CLI11 nlohmann_json::nlohmann_json rispa_warnings)
add_test(NAME bench:plant_smoke COMMAND bench_plant --duration 1 --repetitions 1)
set_tests_properties(bench:plant_smoke PROPERTIES LABELS bench)
