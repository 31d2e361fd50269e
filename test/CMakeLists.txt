find_package(GTest REQUIRED)
include(GoogleTest)

# zenith_test(<name> LABEL <label> TIMEOUT <s> [RESOURCE_LOCK <r>] SOURCES ... [LIBS ...]):
# a GoogleTest executable whose tests are registered with CTest one by one, labelled,
# timed out, and serialised on a resource when given.
function(zenith_test name)
  cmake_parse_arguments(ARG "" "LABEL;TIMEOUT;RESOURCE_LOCK" "SOURCES;LIBS" ${ARGN})
  set(lock)
  if(ARG_RESOURCE_LOCK)
    set(lock RESOURCE_LOCK ${ARG_RESOURCE_LOCK})
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest_main GTest::gmock ${ARG_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  zenith_target_defaults(${name})
  target_compile_definitions(${name} PRIVATE ZENITH_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    ZENITH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS ${ARG_LABEL} TIMEOUT ${ARG_TIMEOUT} ${lock})
endfunction()

zenith_test(core_unit_tests LABEL unit TIMEOUT 120
  SOURCES
    unit/codec_test.cpp
    unit/detect_test.cpp
    unit/io_test.cpp
    unit/trajectory_test.cpp
    unit/calib_test.cpp
    unit/localize_test.cpp
    unit/map_test.cpp
    unit/marginal_covariance_test.cpp
    unit/landmark_placement_test.cpp
    unit/keyframes_test.cpp
    unit/incremental_map_test.cpp
    support/warehouse.cpp
    unit/map_file_crash_test.cpp
    unit/detect_input_test.cpp
    unit/detect_faint_and_foreign_test.cpp
    unit/homography_test.cpp
    unit/stats_test.cpp
    unit/stargazer_test.cpp
  LIBS zenith::core zenith::camera opencv_imgcodecs opencv_imgproc opencv_calib3d Ceres::ceres)

# Whole frames of every named simulator scenario: recall per scenario (detection issue),
# and the localizer's predicted search.
zenith_test(detect_scenario_tests LABEL unit TIMEOUT 300
  SOURCES unit/detect_scenario_test.cpp unit/detect_real_images_test.cpp
    unit/predicted_search_test.cpp
  LIBS zenith::core opencv_imgcodecs)

# Every scenario's detections at full precision: make test-portable compares the SIMD
# build's with the portable loops'.
add_executable(detect_digest unit/detect_digest.cpp)
target_link_libraries(detect_digest PRIVATE zenith::core)
zenith_target_defaults(detect_digest)

# The core alone (make test-arm64, cross-built and run under qemu-user): the tests above.
if(ZENITH_CORE_ONLY)
  return()
endif()

# DDS Security keystores (SROS2 layout), checked with the openssl command line too.
find_package(OpenSSL 3 REQUIRED)
zenith_test(security_tests LABEL unit TIMEOUT 120
  SOURCES unit/security_test.cpp
  LIBS zenith::security OpenSSL::Crypto)

# Install into a temporary prefix, then build a consumer that find_package(zenith).
add_test(NAME install_and_find_package
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install_consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_check
    "-DCONSUMER_CXX_FLAGS=${CMAKE_CXX_FLAGS}"
    "-DCONSUMER_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer/check_install.cmake)
set_tests_properties(install_and_find_package PROPERTIES LABELS integration TIMEOUT 300)

# Benchmarks: `make bench` runs them in full; CTest runs a short smoke pass (label bench).
find_package(benchmark REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(APRILTAG REQUIRED IMPORTED_TARGET apriltag)
find_package(OpenCV 4 REQUIRED COMPONENTS aruco)
add_executable(zenith_bench bench/bench_main.cpp bench/detect_bench.cpp bench/calib_bench.cpp bench/localize_bench.cpp bench/map_bench.cpp support/warehouse.cpp)
target_link_libraries(zenith_bench PRIVATE zenith::core benchmark::benchmark PkgConfig::APRILTAG
  opencv_aruco opencv_imgproc opencv_imgcodecs opencv_calib3d)
target_include_directories(zenith_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
zenith_target_defaults(zenith_bench)
# The 4x map build (about 20 s) is left to `make bench`.
add_test(NAME bench_smoke COMMAND zenith_bench --benchmark_min_time=0.01 --benchmark_filter=-ZenithMapBuild/4)
set_tests_properties(bench_smoke PROPERTIES LABELS bench TIMEOUT 300)

add_test(NAME cli_end_to_end COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/cli_test.sh $<TARGET_FILE:zenith> ${PROJECT_SOURCE_DIR}/config)
set_tests_properties(cli_end_to_end PROPERTIES LABELS integration TIMEOUT 120)

# DDS: real Cyclone participants in two processes on loopback.
zenith_test(runtime_tests LABEL unit TIMEOUT 60
  SOURCES unit/runtime_test.cpp
  LIBS zenith::runtime)

add_executable(dds_echo_peer integration/dds_echo_peer.cpp)
target_link_libraries(dds_echo_peer PRIVATE zenith::dds)
zenith_target_defaults(dds_echo_peer)
zenith_test(dds_tests LABEL integration TIMEOUT 120
  SOURCES integration/dds_test.cpp
  LIBS zenith::dds)
target_compile_definitions(dds_tests PRIVATE ZENITH_DDS_PEER="$<TARGET_FILE:dds_echo_peer>")
# Components that misbehave on purpose (a worker that dies, a deactivation that never
# returns), for the container's tests here and in container_test.sh.
add_library(zenith_test_components MODULE integration/test_components.cpp)
target_link_libraries(zenith_test_components PRIVATE zenith::runtime)
zenith_target_defaults(zenith_test_components)

zenith_test(lifecycle_dds_tests LABEL integration TIMEOUT 120
  SOURCES integration/lifecycle_dds_test.cpp
  LIBS zenith::runtime)
target_compile_definitions(lifecycle_dds_tests PRIVATE
  ZENITH_TEST_COMPONENTS="$<TARGET_FILE:zenith_test_components>")
add_dependencies(lifecycle_dds_tests zenith_test_components)
add_dependencies(dds_tests dds_echo_peer)

# Type names and field layout of every IDL struct against its ROS 2 message definition.
add_test(NAME ros2_message_layout
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/integration/check_ros2_layout.py
    ${PROJECT_SOURCE_DIR}/idl ${CMAKE_CURRENT_SOURCE_DIR}/data/ros2_msgs)
set_tests_properties(ros2_message_layout PROPERTIES LABELS unit TIMEOUT 60)

# Components and container in separate processes on loopback, each test on its own DDS
# domain (see integration/lib.sh).
foreach(script container_test pipeline_test mapping_calibration_test security_test)
  add_test(NAME ${script} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/${script}.sh
    ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(${script} PROPERTIES LABELS integration TIMEOUT 240)
endforeach()

# The StarGazer drop-in, driven by a serial client written from STARGAZER_SERIAL.md.
add_test(NAME stargazer_test COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/integration/stargazer_test.py
  ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(stargazer_test PROPERTIES LABELS integration TIMEOUT 300)

zenith_test(components_tests LABEL integration TIMEOUT 120
  SOURCES integration/components_test.cpp
  LIBS zenith::runtime zenith::messages zenith::camera opencv_imgproc opencv_imgcodecs)
target_compile_definitions(components_tests PRIVATE
  ZENITH_COMPONENTS_LIBRARY="$<TARGET_FILE:zenith_components>"
  ZENITH_COMPONENTS_DIR="$<TARGET_FILE_DIR:zenith_components>")
add_dependencies(components_tests zenith_components)

# Mapping at site scale, 1x / 4x / 16x, per stage (`make bench-map-scale`); CTest runs 1x
# and 4x and checks the map's accuracy and the reported uncertainty.
add_executable(zenith_map_scale_bench bench/map_scale_bench.cpp support/warehouse.cpp)
target_link_libraries(zenith_map_scale_bench PRIVATE zenith::core)
target_include_directories(zenith_map_scale_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
zenith_target_defaults(zenith_map_scale_bench)
add_test(NAME map_scale_smoke COMMAND zenith_map_scale_bench --scales 1,4 --max-shape-error-mm 1.0)
set_tests_properties(map_scale_smoke PROPERTIES LABELS bench TIMEOUT 300)

# The map server's intake: 50 robots at 30 Hz from another process (`make bench-map-scale`);
# CTest runs 10 robots and checks that every observation arrives.
add_executable(zenith_mapper_ingest_bench bench/mapper_ingest_bench.cpp support/warehouse.cpp)
target_link_libraries(zenith_mapper_ingest_bench PRIVATE zenith::runtime zenith::messages zenith::core)
target_include_directories(zenith_mapper_ingest_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(zenith_mapper_ingest_bench PRIVATE ZENITH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  ZENITH_COMPONENTS_LIBRARY="$<TARGET_FILE:zenith_components>")
add_dependencies(zenith_mapper_ingest_bench zenith_components)
zenith_target_defaults(zenith_mapper_ingest_bench)
add_test(NAME mapper_ingest_smoke COMMAND zenith_mapper_ingest_bench --robots 10 --seconds 5)
set_tests_properties(mapper_ingest_smoke PROPERTIES LABELS bench TIMEOUT 120)

# DDS latency and image throughput between processes, next to ddsperf (`make bench`).
add_executable(zenith_dds_bench bench/dds_bench.cpp)
target_link_libraries(zenith_dds_bench PRIVATE zenith::messages)
target_include_directories(zenith_dds_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(zenith_dds_bench PRIVATE ZENITH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
zenith_target_defaults(zenith_dds_bench)
add_test(NAME dds_bench_smoke COMMAND zenith_dds_bench --seconds 1)
set_tests_properties(dds_bench_smoke PROPERTIES LABELS bench TIMEOUT 120)

# Aravis: the GigE Vision fake camera on 127.0.0.1 (one at a time: it owns the GVCP port).
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)
zenith_test(aravis_tests LABEL integration TIMEOUT 120 RESOURCE_LOCK aravis_gvcp
  SOURCES integration/aravis_test.cpp
  LIBS zenith::camera PkgConfig::ARAVIS)

add_executable(fake_ceiling_camera integration/fake_ceiling_camera.cpp)
target_link_libraries(fake_ceiling_camera PRIVATE zenith::core PkgConfig::ARAVIS)
zenith_target_defaults(fake_ceiling_camera)
add_test(NAME aravis_pipeline_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/aravis_pipeline_test.sh
  ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(aravis_pipeline_test PROPERTIES LABELS integration TIMEOUT 240
  RESOURCE_LOCK aravis_gvcp)

# Sustained acquisition from the GigE fake camera next to arv-camera-test (`make bench`).
add_executable(zenith_aravis_bench bench/aravis_bench.cpp)
target_link_libraries(zenith_aravis_bench PRIVATE zenith::camera)
zenith_target_defaults(zenith_aravis_bench)
add_test(NAME aravis_bench_smoke COMMAND zenith_aravis_bench --seconds 2)
set_tests_properties(aravis_bench_smoke PROPERTIES LABELS bench TIMEOUT 120 RESOURCE_LOCK aravis_gvcp)

# Fast DDS as the second vendor, with types from ROS 2's own tools (interop/).
add_subdirectory(interop)

zenith_test(web_server_tests LABEL integration TIMEOUT 60
  SOURCES integration/web_server_test.cpp
  LIBS zenith::web zenith::messages opencv_imgcodecs PkgConfig::CPP_HTTPLIB
    nlohmann_json::nlohmann_json)

# The web monitor in a real browser (headless Chromium over the DevTools protocol, with
# Debian's chromium, python3-websocket and python3-pil); screenshots in web-artifacts/.
add_test(NAME web_monitor_browser_test
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/web/web_monitor_test.py
    ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/web-artifacts)
set_tests_properties(web_monitor_browser_test PROPERTIES LABELS integration TIMEOUT 240)

# The web monitor under load (test/web/web_load_test.py): a fleet without cameras and
# pages in one headless Chromium. Here a short run; `make web-load` runs the issue's 10
# robots at 30 Hz with 20 pages for 10 minutes.
add_executable(web_fleet_publisher web/fleet_publisher.cpp)
target_link_libraries(web_fleet_publisher PRIVATE zenith::messages zenith::runtime opencv_imgproc)
zenith_target_defaults(web_fleet_publisher)
add_test(NAME web_load_smoke
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/web/web_load_test.py
    ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/web-artifacts 3 30 3 40)
set_tests_properties(web_load_smoke PROPERTIES LABELS integration TIMEOUT 240)
