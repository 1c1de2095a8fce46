rispa_add_test(NAME model_tests LABEL unit
  SOURCES
    test_hcs_dynamics.cpp
    test_params_config.cpp
    test_presets.cpp
    test_references.cpp
    test_ring_parameters.cpp
    test_sensor_curve.cpp
    test_trajectory.cpp
    test_trajectory_fuzz_findings.cpp
    test_trajectory_stream.cpp
    test_toml_text.cpp
  LIBS rispa::model)

rispa_add_test(NAME model_sim_tests LABEL sim
  SOURCES
    test_simulated_plant.cpp
    test_step_tool.cpp
  LIBS rispa::model)
target_compile_definitions(model_sim_tests PRIVATE RISPA_DESIGN_BINARY="$<TARGET_FILE:rispa-design>")
add_dependencies(model_sim_tests rispa-design)

# The allocation check compiles the plant's sources itself, with Eigen's run-time malloc check enabled in
# every one of them (EIGEN_RUNTIME_NO_MALLOC must be defined where the Eigen code is instantiated).
set(model_src ${PROJECT_SOURCE_DIR}/model/src)
rispa_add_test(NAME model_alloc_tests LABEL sim
  SOURCES
    test_plant_allocation.cpp
    ${model_src}/hcs_dynamics.cpp
    ${model_src}/hcs_parameters.cpp
    ${model_src}/ring_parameters.cpp
    ${model_src}/sensor_curve.cpp
    ${model_src}/simulated_plant.cpp
  LIBS Eigen3::Eigen)
target_include_directories(model_alloc_tests PRIVATE ${PROJECT_SOURCE_DIR}/model/include)
target_compile_definitions(model_alloc_tests PRIVATE EIGEN_RUNTIME_NO_MALLOC)
