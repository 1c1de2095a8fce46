# Cross-build for a Raspberry Pi 4/5 class board (arm64) with Debian's g++-aarch64-linux-gnu.
# The arm64 -dev packages come from Debian multiarch (scripts/setup --cross installs them: the arm64
# libraries the tree links, libtomlplusplus-dev:arm64 libgpiod-dev:arm64 libi2c-dev:arm64
# libsystemd-dev:arm64; the header-only Eigen, CLI11, nlohmann-json and Catch2 are architecture
# independent). Tests run under qemu-aarch64 user-mode emulation (scripts/cross-test).
# Use: cmake -B build-arm64 -DCMAKE_TOOLCHAIN_FILE=scripts/cmake/aarch64-linux-gnu.cmake
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu /usr/lib/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig")
# The test executables (catch_discover_tests at build time, ctest) run under user-mode emulation.
# No -L: the arm64 loader and libc are the multiarch libc6:arm64 the -dev packages pull in, the same
# ones a test's child processes get through binfmt_misc (scripts/cross-test registers it).
find_program(RISPA_QEMU_AARCH64 NAMES qemu-aarch64-static qemu-aarch64 REQUIRED)
set(CMAKE_CROSSCOMPILING_EMULATOR ${RISPA_QEMU_AARCH64})
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE arm64)
