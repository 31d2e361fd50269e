# zenith::camera: frame sources behind one interface (ZENITH_CORE_ONLY: without Aravis).
if(ZENITH_CORE_ONLY)
  zenith_library(camera SOURCES src/image_file_source.cpp src/simulated_camera.cpp)
  target_link_libraries(zenith_camera
    PUBLIC zenith::core opencv_core
    PRIVATE opencv_imgcodecs opencv_imgproc)
  return()
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)
zenith_library(camera SOURCES
  src/image_file_source.cpp
  src/simulated_camera.cpp
  src/aravis_options.cpp
  src/aravis_source.cpp
)
target_link_libraries(zenith_camera
  PUBLIC zenith::core opencv_core
  PRIVATE opencv_imgcodecs opencv_imgproc PkgConfig::ARAVIS yaml-cpp)
