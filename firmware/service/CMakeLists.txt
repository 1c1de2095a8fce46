# rispa_service: telemetry queue and writer, log channel, command socket and client, RT set-up,
# periodic clocks, timing statistics, sd_notify. The reusable parts rispad is built from.
rispa_add_library(service
  SOURCES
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
  INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE PkgConfig::SYSTEMD PkgConfig::ZSTD)
