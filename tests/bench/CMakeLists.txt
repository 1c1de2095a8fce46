# Benchmarks: executables that print figures (median, p99, ratios), not timed unit tests.
# Each area keeps its own list; scripts/bench runs them from a Release build.
include(${CMAKE_CURRENT_SOURCE_DIR}/model.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/control.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/firmware.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/drivers.cmake)
