rispa_add_library(model
  SOURCES
    src/bounded_text.cpp
    src/hcs_dynamics.cpp
    src/hcs_parameters.cpp
    src/includes.cpp
    src/include_edit.cpp
    src/irregular_peristalsis_reference.cpp
    src/overrides.cpp
    src/params_config.cpp
    src/peristalsis_reference.cpp
    src/presets.cpp
    src/regulation_reference.cpp
    src/ring_parameters.cpp
    src/section_reader.cpp
    src/sensor_curve.cpp
    src/simulated_plant.cpp
    src/stroke.cpp
    src/text_file.cpp
    src/toml_text.cpp
    src/trajectory_reference.cpp
    src/trajectory_rows.cpp
    src/trajectory_stream.cpp
  INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/include
  PUBLIC Eigen3::Eigen PkgConfig::TOMLPP)
