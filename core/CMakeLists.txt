# zenith::core: every algorithm, pure C++ (no DDS, no Aravis, no components).
zenith_library(core SOURCES
  landmark/codec.cpp
  landmark/landmark_type.cpp
  landmark/generator.cpp
  io/files.cpp
  geometry/pose.cpp
  geometry/robot_config.cpp
  geometry/homography.cpp
  camera_model/camera_model.cpp
  landmark/landmark_map.cpp
  map/map_update.cpp
  sim/scene.cpp
  sim/renderer.cpp
  sim/scenario.cpp
  sim/trajectory.cpp
  calib/board.cpp
  calib/calibration.cpp
  localize/localizer.cpp
  localize/predicted_search.cpp
  map/map_builder.cpp
  map/marginal_covariance.cpp
  map/landmark_placement.cpp
  map/keyframes.cpp
  map/observation_gate.cpp
  map/landmark_vetting.cpp
  stargazer/protocol.cpp
  stargazer/records.cpp
  stargazer/emulator.cpp
  stargazer/parameters_file.cpp
)
# Private headers (io/yaml_util.hpp, detect stage headers) live next to the sources.
target_include_directories(zenith_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# Nothing here reads errno after a math function, so sqrt and the like may compile to
# their instructions: no library fallback, no branch, loops free to vectorise.
target_compile_options(zenith_core PRIVATE -fno-math-errno)
if(ZENITH_PORTABLE_KERNELS)
  target_compile_definitions(zenith_core PRIVATE ZENITH_PORTABLE_KERNELS)
endif()
target_link_libraries(zenith_core
  PUBLIC Eigen3::Eigen opencv_core
  PRIVATE Ceres::ceres opencv_imgproc opencv_imgcodecs opencv_calib3d yaml-cpp PkgConfig::CAIRO)
configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/include/zenith/version.hpp @ONLY)
target_include_directories(zenith_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/zenith/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/zenith)
target_sources(zenith_core PRIVATE
  detect/threshold.cpp
  detect/blobs.cpp
  detect/blob_filter.cpp
  detect/grouping.cpp
  detect/reference_search.cpp
  detect/grid_decode.cpp
  detect/photometry.cpp
  detect/cell_check.cpp
  detect/id_matching.cpp
  detect/light_between_cells.cpp
  detect/isolation.cpp
  detect/blobs_on_landmark.cpp
  detect/centroid_refinement.cpp
  detect/second_look.cpp
  detect/predicted_cells.cpp
  detect/detector.cpp
  detect/debug_overlay.cpp
)
