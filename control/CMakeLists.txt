# control/: Riccati numerics, the Riccati table, the FH-SDRE and SDRE controllers, the estimator and the
# closed-loop simulation harness. Depends on model/ only.
add_library(rispa_control
  src/controller_config.cpp
  src/program_plan.cpp
  src/controller.cpp
)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/closed_loop.cpp)
  target_sources(rispa_control PRIVATE src/closed_loop.cpp)
endif()
add_library(rispa::control ALIAS rispa_control)
target_include_directories(rispa_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rispa_control PUBLIC rispa::model PRIVATE rispa_warnings)
