# rispa-web: the browser view of rispad (an unprivileged process of its own). cpp-httplib is Debian's
# libcpp-httplib-dev (Debian builds it as a shared library: its pkg-config flags must match that build); the
# page (page/index.html, plain canvas, nothing fetched from elsewhere) is compiled in. Without the library
# rispa-web is not built (scripts/setup installs it).
pkg_check_modules(HTTPLIB IMPORTED_TARGET cpp-httplib>=0.11)
if(NOT HTTPLIB_FOUND)
  message(WARNING "cpp-httplib not found (apt-get install libcpp-httplib-dev): rispa-web is not built")
  return()
endif()

add_library(rispa_web_core STATIC access.cpp feed.cpp history.cpp)
target_include_directories(rispa_web_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rispa_web_core PUBLIC rispa::service nlohmann_json::nlohmann_json PRIVATE rispa_warnings)

# The page as a C++ string literal, regenerated when it changes.
set(page ${CMAKE_CURRENT_SOURCE_DIR}/page/index.html)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${page})
file(READ ${page} page_text)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/generated/page.inc "R\"rispa_page(${page_text})rispa_page\"\n")

add_executable(rispa-web main.cpp)
target_include_directories(rispa-web PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(rispa-web PRIVATE rispa_web_core PkgConfig::HTTPLIB CLI11::CLI11 Threads::Threads rispa_warnings)
install(TARGETS rispa-web RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
