# Commissioning a rig: the sensor calibration's arithmetic and session (rispactl calibrate sensors) and the
# model identification's session (rispactl identify).
add_library(rispa_commissioning STATIC sensor_calibration.cpp calibrate_sensors.cpp identify_rig.cpp)
target_include_directories(rispa_commissioning PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rispa_commissioning PUBLIC rispa::model rispa::identification nlohmann_json::nlohmann_json PRIVATE rispa_warnings)
