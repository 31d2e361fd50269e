cmake_minimum_required(VERSION 3.22)
project(zenith VERSION 0.1.0 DESCRIPTION "Indoor localization from ceiling landmarks" LANGUAGES C CXX)

# Options ---------------------------------------------------------------------------
option(ZENITH_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(ZENITH_BUILD_TESTS "Build the unit, integration and benchmark tests" ON)
option(BUILD_SHARED_LIBS "Build the zenith libraries as shared libraries" ON)
option(ZENITH_FUZZ "Build the libFuzzer targets (clang; the fuzz preset, make fuzz)" OFF)
option(ZENITH_CORE_ONLY
  "Build only the core library, the image-file and simulated cameras and their tests: no DDS, Aravis, components or tools (make test-arm64)" OFF)
option(ZENITH_PORTABLE_KERNELS
  "Compile the detector's portable loops instead of its SSE2 / NEON kernels (make test-portable)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(GNUInstallDirs)
# Installed binaries find the installed libraries next to them.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(ZenithTargetDefaults)
include(ZenithIdl)

# Dependencies (all from Debian; tools/setup-debian.sh installs them) -----------------
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(Ceres 2 REQUIRED)
include(ZenithSysroot)
zenith_reroot_in_sysroot(Ceres::ceres)  # cross builds (make test-arm64); nothing otherwise
find_package(yaml-cpp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)  # drawing: printable landmarks, plots
if(NOT ZENITH_CORE_ONLY)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(CycloneDDS 0.10 REQUIRED)
endif()

# Layers, each using only those above it (see ARCHITECTURE.md) -------------------------
add_subdirectory(core)
add_subdirectory(camera)
if(NOT ZENITH_CORE_ONLY)
  add_subdirectory(idl)
  add_subdirectory(components)
  add_subdirectory(tools)
endif()

if(ZENITH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()
if(ZENITH_FUZZ)
  add_subdirectory(test/fuzz)
endif()

# Package export: find_package(zenith) after cmake --install ---------------------------
include(CMakePackageConfigHelpers)
install(EXPORT zenithTargets NAMESPACE zenith:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/zenith)
configure_package_config_file(cmake/zenithConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/zenithConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/zenith)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/zenithConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/zenithConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/zenithConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/zenith)
install(DIRECTORY config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/zenith/config)

# Formatting: the committed .clang-format settles layout --------------------------------
find_program(CLANG_FORMAT_EXE NAMES clang-format clang-format-14)
if(CLANG_FORMAT_EXE)
  file(GLOB_RECURSE ZENITH_FORMAT_SOURCES CONFIGURE_DEPENDS
    ${CMAKE_CURRENT_SOURCE_DIR}/core/*.[ch]pp ${CMAKE_CURRENT_SOURCE_DIR}/camera/*.[ch]pp
    ${CMAKE_CURRENT_SOURCE_DIR}/tools/*.[ch]pp ${CMAKE_CURRENT_SOURCE_DIR}/test/*.[ch]pp
    ${CMAKE_CURRENT_SOURCE_DIR}/components/*.[ch]pp)
  add_custom_target(format-check
    COMMAND ${CLANG_FORMAT_EXE} --dry-run --Werror ${ZENITH_FORMAT_SOURCES}
    COMMENT "Checking formatting against .clang-format" VERBATIM)
  add_custom_target(format
    COMMAND ${CLANG_FORMAT_EXE} -i ${ZENITH_FORMAT_SOURCES}
    COMMENT "Formatting sources with .clang-format" VERBATIM)
endif()
