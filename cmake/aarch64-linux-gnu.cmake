# Cross-building for aarch64 (Jetson, Raspberry Pi, i.MX) with Debian's cross tool chain
# (crossbuild-essential-arm64) against an arm64 sysroot (tools/arm64-sysroot.sh); the test
# executables run under qemu-user (qemu-user-static), for test discovery and for ctest.
# cmake -DCMAKE_TOOLCHAIN_FILE=cmake/aarch64-linux-gnu.cmake -DZENITH_ARM64_SYSROOT=DIR
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
# try_compile projects read this file again: the sysroot comes with them.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES ZENITH_ARM64_SYSROOT)
if(NOT ZENITH_ARM64_SYSROOT)
  message(FATAL_ERROR "set ZENITH_ARM64_SYSROOT to an arm64 sysroot (tools/arm64-sysroot.sh)")
endif()
set(CMAKE_SYSROOT ${ZENITH_ARM64_SYSROOT})
set(CMAKE_FIND_ROOT_PATH ${ZENITH_ARM64_SYSROOT})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
set(ENV{PKG_CONFIG_SYSROOT_DIR} ${ZENITH_ARM64_SYSROOT})
set(ENV{PKG_CONFIG_LIBDIR}
    ${ZENITH_ARM64_SYSROOT}/usr/lib/aarch64-linux-gnu/pkgconfig:${ZENITH_ARM64_SYSROOT}/usr/share/pkgconfig)
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64-static;-L;${ZENITH_ARM64_SYSROOT})
