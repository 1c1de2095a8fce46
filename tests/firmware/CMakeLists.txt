add_subdirectory(service)
add_subdirectory(daemon)
add_subdirectory(commissioning)
