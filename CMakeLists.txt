cmake_minimum_required(VERSION 3.25)
project(rispa
  VERSION 0.1.0
  DESCRIPTION "Real-time FH-SDRE controller firmware for the RiSPA soft gastric simulator"
  LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Release is -O2, as RelWithDebInfo: GCC 12's -O3 inlining raises false -Wrestrict and
# -Wmaybe-uninitialized inside libstdc++ and Eigen (GCC bug 105329), which -Werror would turn into
# build failures, and the 4x4 kernels gain nothing measurable from -O3.
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG" CACHE STRING "Release flags" FORCE)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(RISPA_BUILD_TESTS "Build the Catch2 tests and benchmarks" ON)
# The benchmarks print figures, which mean nothing under a sanitizer; the code they drive is the libraries the
# tests already run there. scripts/test leaves them out of the ASan+UBSan build (87 CPU s of its 938).
option(RISPA_BUILD_BENCHES "With RISPA_BUILD_TESTS: build the benchmarks and their smoke tests (ctest -L bench)" ON)
option(RISPA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# A separate configuration (scripts/fuzz: build-fuzz/, clang): the libFuzzer harnesses of tests/fuzz/
# and the libraries they link, all instrumented for coverage with ASan+UBSan. No tests, no executables.
option(RISPA_FUZZ "Build the libFuzzer harnesses (clang only; implies RISPA_BUILD_TESTS=OFF)" OFF)
if(RISPA_FUZZ)
  set(RISPA_BUILD_TESTS OFF CACHE BOOL "Build the Catch2 tests and benchmarks" FORCE)
endif()
option(RISPA_TSAN "Build with ThreadSanitizer (scripts/test builds and runs only the daemon and service tests so)" OFF)
if((RISPA_SANITIZE OR RISPA_FUZZ) AND RISPA_TSAN)
  message(FATAL_ERROR "RISPA_TSAN excludes RISPA_SANITIZE and RISPA_FUZZ: use separate build folders")
endif()

# Unity builds: CMake compiles a target's sources up to sixteen at a time as one translation unit, so that the
# headers they share (Eigen, Catch2, nlohmann/json, the project's own) are parsed and their templates
# instantiated once per batch instead of once per file. Cold, two cores: the normal build 7.5 min one file at a
# time, 4.6 min in batches of eight, 4.2 in batches of sixteen. scripts/lint.py runs clang-tidy over the same
# batches. Off (-DRISPA_UNITY_BUILD=OFF) for a debugging session that wants one file recompiled alone.
option(RISPA_UNITY_BUILD "Compile each target's sources in batches of sixteen (CMake unity builds)" ON)
set(CMAKE_UNITY_BUILD ${RISPA_UNITY_BUILD})
set(CMAKE_UNITY_BUILD_BATCH_SIZE 16)

include(GNUInstallDirs)

# ---- Dependencies: Debian 12 packages only (see README "Dependencies") ----
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus>=3.3)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(NETTLE REQUIRED IMPORTED_TARGET nettle>=3.8)
if(RISPA_FUZZ)
  # Debian builds toml++ as a shared library (TOML_HEADER_ONLY=0), without coverage or sanitizers: the fuzz
  # build compiles the parser from its headers instead, so that libFuzzer and ASan/UBSan see inside it.
  set_target_properties(PkgConfig::TOMLPP PROPERTIES INTERFACE_COMPILE_OPTIONS "-DTOML_HEADER_ONLY=1"
                                                     INTERFACE_LINK_LIBRARIES "")
endif()
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod>=1.6 libgpiodcxx>=1.6)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd>=252)
find_package(CLI11 2.1 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_library(I2C_LIBRARY NAMES i2c REQUIRED)
find_path(I2C_INCLUDE_DIR NAMES i2c/smbus.h REQUIRED)
add_library(rispa_i2c INTERFACE)
target_link_libraries(rispa_i2c INTERFACE ${I2C_LIBRARY})
target_include_directories(rispa_i2c SYSTEM INTERFACE ${I2C_INCLUDE_DIR})
find_package(Threads REQUIRED)

# ---- Linker: lld (Debian's lld, scripts/setup) links the test executables, each carrying the debug info of the
# Eigen-heavy objects, in a third of GNU ld's CPU time (control_unit_tests: 3.1 s vs 9.3 s). GNU ld without it.
include(CheckLinkerFlag)
check_linker_flag(CXX -fuse-ld=lld RISPA_HAVE_LLD)
if(RISPA_HAVE_LLD)
  add_link_options(-fuse-ld=lld)
endif()

# ---- Project-wide compile options (project code only, not dependencies) ----
add_library(rispa_warnings INTERFACE)
target_compile_options(rispa_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Werror -Wconversion -Wsign-conversion -Wshadow
  -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wdouble-promotion)

# rispa_add_library(<name> SOURCES ... [INCLUDE_DIR <dir>] [PUBLIC ...] [PRIVATE ...]): the project library
# rispa_<name>, also called rispa::<name>, with <dir> as its public header folder, linked with the project's
# warnings.
function(rispa_add_library name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "INCLUDE_DIR" "SOURCES;PUBLIC;PRIVATE")
  add_library(rispa_${name} ${arg_SOURCES})
  add_library(rispa::${name} ALIAS rispa_${name})
  if(arg_INCLUDE_DIR)
    target_include_directories(rispa_${name} PUBLIC ${arg_INCLUDE_DIR})
  endif()
  target_link_libraries(rispa_${name} PUBLIC ${arg_PUBLIC} PRIVATE ${arg_PRIVATE} rispa_warnings)
endfunction()

if(RISPA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(RISPA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "RISPA_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage feedback for every library under test; the harnesses link libFuzzer's main().
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(RISPA_TSAN)
  # -Wno-tsan: GCC 12 warns that TSan does not model std::atomic_thread_fence (TimingStats' seqlock).
  # Every field those fences order is itself a std::atomic, so TSan still sees every access; the
  # warning only must not fail the -Werror build.
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -Wno-tsan)
  add_link_options(-fsanitize=thread)
endif()

add_subdirectory(model)
add_subdirectory(control)
add_subdirectory(drivers)
add_subdirectory(firmware)
add_subdirectory(config)
if(RISPA_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(RISPA_BUILD_TESTS)
  find_package(Catch2 2.13 REQUIRED)
  include(CTest)
  include(Catch)
  add_subdirectory(tests)
endif()

# ---- Debian package for the board (cpack -G DEB) ----
set(CPACK_PACKAGE_NAME rispa)
set(CPACK_PACKAGE_CONTACT "RiSPA firmware maintainers <rispa@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA "${CMAKE_CURRENT_SOURCE_DIR}/config/debian/postinst;${CMAKE_CURRENT_SOURCE_DIR}/config/debian/conffiles")
include(CPack)
