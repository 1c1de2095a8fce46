# Filled in by the control issue: Riccati numerics, table, FH-SDRE, estimator.
add_library(rispa_control INTERFACE)
add_library(rispa::control ALIAS rispa_control)
target_link_libraries(rispa_control INTERFACE rispa::model)
