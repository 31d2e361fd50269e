find_package(PkgConfig REQUIRED)
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)
# zenith::camera: frame sources behind one interface.
zenith_library(camera SOURCES
  src/image_file_source.cpp
  src/simulated_camera.cpp
  src/aravis_options.cpp
  src/aravis_source.cpp
)
target_link_libraries(zenith_camera
  PUBLIC zenith::core opencv_core
  PRIVATE opencv_imgcodecs opencv_imgproc PkgConfig::ARAVIS yaml-cpp)
