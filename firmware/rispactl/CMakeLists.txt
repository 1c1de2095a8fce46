# rispactl: the command-socket client. The request building is a small library of its own so the
# tests can check it without a socket.
add_library(rispactl_requests STATIC requests.cpp)
target_include_directories(rispactl_requests PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rispactl_requests PUBLIC nlohmann_json::nlohmann_json PRIVATE rispa_warnings)

add_executable(rispactl main.cpp watch.cpp)
target_link_libraries(rispactl PRIVATE rispactl_requests rispa_commissioning rispa::service CLI11::CLI11 rispa_warnings)
install(TARGETS rispactl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
