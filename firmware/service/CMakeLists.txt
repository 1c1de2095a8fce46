# rispa_service: telemetry queue and writer, log channel, command socket and client, RT set-up,
# periodic clocks, timing statistics, sd_notify. The reusable parts rispad is built from.
add_library(rispa_service
  src/command_client.cpp
  src/command_server.cpp
  src/csv_file.cpp
  src/latency_probe.cpp
  src/log_channel.cpp
  src/notifier.cpp
  src/periodic_clock.cpp
  src/rt_readiness.cpp
  src/rt_setup.cpp
  src/runtime_dir.cpp
  src/telemetry_output.cpp
  src/timing_stats.cpp
)
add_library(rispa::service ALIAS rispa_service)
target_include_directories(rispa_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rispa_service
  PUBLIC nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE PkgConfig::SYSTEMD PkgConfig::ZSTD rispa_warnings)
