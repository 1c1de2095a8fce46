# control/: Riccati numerics, the Riccati table, the FH-SDRE and SDRE controllers, the estimator and the
# closed-loop simulation harness. Depends on model/ only.
add_library(rispa_control
  src/bounded_reference.cpp
  src/closed_loop.cpp
  src/controller.cpp
  src/controller_config.cpp
  src/estimator.cpp
  src/excitation.cpp
  src/plan_builder.cpp
  src/plan_design.cpp
  src/program_plan.cpp
  src/riccati.cpp
  src/riccati_decompositions.cpp
)
add_library(rispa::control ALIAS rispa_control)
target_include_directories(rispa_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rispa_control PUBLIC rispa::model Threads::Threads PRIVATE rispa_warnings)

# The continuous-time Riccati solvers: only rispa-design (and its tests) use them.
add_library(rispa_continuous_riccati src/continuous_riccati.cpp)
add_library(rispa::continuous_riccati ALIAS rispa_continuous_riccati)
target_link_libraries(rispa_continuous_riccati PUBLIC rispa::control PRIVATE rispa_warnings)

# Model identification (the fit): rispa-design, rispactl and their tests; the daemon only runs the excitation.
add_library(rispa_identification src/identification.cpp src/identification_report.cpp)
add_library(rispa::identification ALIAS rispa_identification)
target_link_libraries(rispa_identification PUBLIC rispa::control nlohmann_json::nlohmann_json PRIVATE rispa_warnings)
