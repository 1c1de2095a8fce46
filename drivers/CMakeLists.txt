# Interim: the public headers are in place; the libraries follow (rispa_drivers, rispa_drivers_sim).
add_library(rispa_drivers INTERFACE)
add_library(rispa::drivers ALIAS rispa_drivers)
target_include_directories(rispa_drivers INTERFACE ${PROJECT_SOURCE_DIR})
