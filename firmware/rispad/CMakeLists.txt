# rispa_daemon: everything of rispad but main() (tests link it in-process); rispad: the executable.
rispa_add_library(daemon
  SOURCES
    src/check_rt.cpp
    src/command_handler.cpp
    src/configuration.cpp
    src/can_bus_watch.cpp
    src/control_loop.cpp
    src/daemon.cpp
    src/daemon_sections_loader.cpp
    src/device_hardware.cpp
    src/envelope_guard.cpp
    src/fault.cpp
    src/hardware_factory.cpp
    src/identify_command.cpp
    src/reload_model_command.cpp
    src/inject_command.cpp
    src/calibrate_command.cpp
    src/linux_transports.cpp
    src/log_messages.cpp
    src/mailbox.cpp
    src/marker_book.cpp
    src/output_shaper.cpp
    src/program.cpp
    src/program_request.cpp
    src/protocol.cpp
    src/protocol_runner.cpp
    src/safety_hooks.cpp
    src/saturation_monitor.cpp
    src/section_parsers.cpp
    src/signal_policy.cpp
    src/sim_faults.cpp
    src/sim_transports.cpp
    src/state_machine.cpp
    src/subscriptions.cpp
    src/telemetry_header.cpp
    src/telemetry_record.cpp
    src/telemetry_summary.cpp
  INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC rispa::model rispa::control rispa::drivers rispa_drivers_sim rispa::service
         nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE PkgConfig::NETTLE)

# The telemetry header's firmware commit, baked in at configure time ("unknown" outside a git checkout;
# "-dirty" with uncommitted changes then). Only telemetry_header.cpp includes it.
set(RISPA_GIT_COMMIT "unknown")
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE rispa_commit RESULT_VARIABLE rispa_commit_rc OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(rispa_commit_rc EQUAL 0)
    set(RISPA_GIT_COMMIT "${rispa_commit}")
    execute_process(COMMAND ${GIT_EXECUTABLE} diff --quiet HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                    RESULT_VARIABLE rispa_dirty ERROR_QUIET)
    if(NOT rispa_dirty EQUAL 0)
      string(APPEND RISPA_GIT_COMMIT "-dirty")
    endif()
  endif()
endif()
configure_file(build_info.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/rispa/daemon/build_info.hpp @ONLY)
target_include_directories(rispa_daemon PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

add_executable(rispad src/main.cpp)
target_link_libraries(rispad PRIVATE rispa_daemon CLI11::CLI11 rispa_warnings)
install(TARGETS rispad RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
