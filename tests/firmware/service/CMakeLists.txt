# Tests of firmware/service and rispactl, plus two test-support pieces the daemon's tests use:
#   rispa_alloc_counter   (OBJECT library) replaces operator new/delete, counts per thread
#   rispa_notify_listener (header-only)    a stand-in for systemd's NOTIFY_SOCKET
add_library(rispa_alloc_counter OBJECT alloc_counter.cpp)
target_include_directories(rispa_alloc_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rispa_alloc_counter PRIVATE rispa_warnings)

add_library(rispa_notify_listener INTERFACE)
target_include_directories(rispa_notify_listener INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

rispa_add_test(NAME service_tests LABEL firmware
  SOURCES
    test_alloc_counter.cpp
    test_command_server.cpp
    test_log_channel.cpp
    test_notifier.cpp
    test_periodic_clock.cpp
    test_rispactl.cpp
    test_rt_readiness.cpp
    test_rt_setup.cpp
    test_runtime_dir.cpp
    test_spsc_ring.cpp
    test_systemd_unit.cpp
    test_telemetry_writer.cpp
    test_timing_stats.cpp
  LIBS rispa::service rispactl_requests rispa_alloc_counter rispa_notify_listener)
add_dependencies(service_tests rispactl)
target_compile_definitions(service_tests PRIVATE
  RISPACTL_PATH="$<TARGET_FILE:rispactl>"
  RISPAD_UNIT_PATH="${PROJECT_SOURCE_DIR}/config/rispad.service"
  RISPA_WEB_UNIT_PATH="${PROJECT_SOURCE_DIR}/config/rispa-web.service"
  RISPA_SANITIZED=$<OR:$<BOOL:${RISPA_SANITIZE}>,$<BOOL:${RISPA_TSAN}>>)
