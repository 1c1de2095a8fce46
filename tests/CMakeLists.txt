# One Catch2 main, compiled once and shared by every test executable.
add_library(rispa_catch_main STATIC support/catch_main.cpp)
target_link_libraries(rispa_catch_main PUBLIC Catch2::Catch2)
# Catch2's runner and reporters, not code under test: unoptimised, it compiles in two thirds of the time
# (36 s against 56 s under ASan+UBSan) and the tests run as fast.
target_compile_options(rispa_catch_main PRIVATE -O0)

# rispa_add_test(NAME <exe> LABEL <label> SOURCES ... LIBS ...)
# Builds a Catch2 executable and registers each TEST_CASE with ctest, labelled for subsets
# (ctest -L unit|sim|drivers|firmware|kernel|bench).
function(rispa_add_test)
  cmake_parse_arguments(ARG "" "NAME;LABEL" "SOURCES;LIBS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE rispa_catch_main ${ARG_LIBS} rispa_warnings)
  target_compile_definitions(${ARG_NAME} PRIVATE RISPA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Under user-mode emulation (scripts/cross-test) a process's RSS counts the emulator's own code cache: the
  # tests' absolute memory bounds are left out there (RISPA_UNDER_EMULATION), their growth bounds are not.
  if(CMAKE_CROSSCOMPILING_EMULATOR)
    target_compile_definitions(${ARG_NAME} PRIVATE RISPA_UNDER_EMULATION=1)
  endif()
  catch_discover_tests(${ARG_NAME}
    TEST_PREFIX "${ARG_LABEL}:"
    PROPERTIES LABELS ${ARG_LABEL} SKIP_RETURN_CODE 4
    EXTRA_ARGS --warn NoAssertions)
  # The COST of the long tests (long_tests.cmake), read after every folder's discovered tests.
  get_property(test_includes DIRECTORY PROPERTY TEST_INCLUDE_FILES)
  list(REMOVE_ITEM test_includes ${PROJECT_SOURCE_DIR}/tests/long_tests.cmake)
  set_property(DIRECTORY PROPERTY TEST_INCLUDE_FILES ${test_includes} ${PROJECT_SOURCE_DIR}/tests/long_tests.cmake)
endfunction()

add_subdirectory(model)
add_subdirectory(control)
add_subdirectory(drivers)
add_subdirectory(firmware)
if(RISPA_BUILD_BENCHES)
  add_subdirectory(bench)
endif()
add_subdirectory(web)

# The Python scripts (run-sim, bench, analyze_run, readme_results and their metrics module): pyflakes over
# them and their pytest tests, with Debian's python3 (the one a board has), writing nothing into the sources.
find_program(RISPA_PYFLAKES NAMES pyflakes3 pyflakes REQUIRED)
add_test(NAME "scripts:pyflakes" COMMAND ${RISPA_PYFLAKES} ${PROJECT_SOURCE_DIR}/scripts ${PROJECT_SOURCE_DIR}/tests/python
                                          ${PROJECT_SOURCE_DIR}/tests/web)
add_test(NAME "scripts:pytest"
         COMMAND /usr/bin/python3 -B -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python)
set_tests_properties("scripts:pyflakes" "scripts:pytest" PROPERTIES LABELS scripts)
