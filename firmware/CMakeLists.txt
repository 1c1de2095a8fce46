add_subdirectory(service)
add_subdirectory(rispad)
add_subdirectory(rispactl)
add_subdirectory(design)
