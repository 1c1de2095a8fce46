# Commissioning a rig: the sensor calibration's arithmetic and session (rispactl calibrate sensors).
add_library(rispa_commissioning STATIC sensor_calibration.cpp calibrate_sensors.cpp)
target_include_directories(rispa_commissioning PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rispa_commissioning PUBLIC rispa::model nlohmann_json::nlohmann_json PRIVATE rispa_warnings)
