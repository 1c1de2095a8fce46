# control/: Riccati numerics, the Riccati table, the FH-SDRE and SDRE controllers, the estimator and the
# closed-loop simulation harness. Depends on model/ only.
rispa_add_library(control
  SOURCES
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
  INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC rispa::model Threads::Threads)

# The continuous-time Riccati solvers: only rispa-design (and its tests) use them.
rispa_add_library(continuous_riccati SOURCES src/continuous_riccati.cpp PUBLIC rispa::control)

# Model identification (the fit): rispa-design, rispactl and their tests; the daemon only runs the excitation.
rispa_add_library(identification SOURCES src/identification.cpp src/identification_report.cpp
  PUBLIC rispa::control nlohmann_json::nlohmann_json)
