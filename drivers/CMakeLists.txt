# Filled in by the drivers issue: HAL interfaces, Linux backends, mock devices.
add_library(rispa_drivers INTERFACE)
add_library(rispa::drivers ALIAS rispa_drivers)
