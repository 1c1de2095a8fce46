# rispa_daemon: everything of rispad but main() (tests link it in-process); rispad: the executable.
add_library(rispa_daemon
  src/check_rt.cpp
  src/command_handler.cpp
  src/configuration.cpp
  src/control_loop.cpp
  src/daemon.cpp
  src/daemon_sections_loader.cpp
  src/device_hardware.cpp
  src/driver_configs.cpp
  src/envelope_guard.cpp
  src/fault.cpp
  src/hardware_factory.cpp
  src/inject_command.cpp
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
  src/section_parsers.cpp
  src/signal_policy.cpp
  src/sim_faults.cpp
  src/sim_transports.cpp
  src/state_machine.cpp
  src/telemetry_record.cpp
  src/telemetry_summary.cpp
)
add_library(rispa::daemon ALIAS rispa_daemon)
target_include_directories(rispa_daemon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rispa_daemon
  PUBLIC rispa::model rispa::control rispa::drivers rispa_drivers_sim rispa::service nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE rispa_warnings)

add_executable(rispad src/main.cpp)
target_link_libraries(rispad PRIVATE rispa_daemon CLI11::CLI11 rispa_warnings)
install(TARGETS rispad RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
