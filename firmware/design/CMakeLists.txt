# rispa-design: offline design tools (open-loop step response, Riccati solutions).
add_executable(rispa-design main.cpp step_command.cpp riccati_command.cpp gains_command.cpp
  identify_command.cpp telemetry_table.cpp)
target_link_libraries(rispa-design PRIVATE rispa::model rispa::control rispa::continuous_riccati rispa::identification CLI11::CLI11 rispa_warnings)
install(TARGETS rispa-design RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
