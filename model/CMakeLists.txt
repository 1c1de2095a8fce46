add_library(rispa_model
  src/hcs_dynamics.cpp
  src/hcs_parameters.cpp
  src/section_reader.cpp
)
add_library(rispa::model ALIAS rispa_model)
target_include_directories(rispa_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rispa_model PUBLIC Eigen3::Eigen PkgConfig::TOMLPP PRIVATE rispa_warnings)
