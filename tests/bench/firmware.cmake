# bench_loop: the whole rispad loop in-process on a virtual clock: allocations and compute per period.
add_executable(bench_loop ${CMAKE_CURRENT_LIST_DIR}/bench_loop.cpp)
target_include_directories(bench_loop PRIVATE ${PROJECT_SOURCE_DIR}/tests/firmware/daemon
                                              ${PROJECT_SOURCE_DIR}/tests/firmware/service)
target_compile_definitions(bench_loop PRIVATE RISPA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_loop PRIVATE rispa_daemon rispa_alloc_counter CLI11::CLI11 nlohmann_json::nlohmann_json rispa_warnings)
add_test(NAME bench:loop_smoke COMMAND bench_loop --periods 500)
set_tests_properties(bench:loop_smoke PROPERTIES LABELS bench)
