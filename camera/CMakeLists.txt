# zenith::camera: frame sources behind one interface.
zenith_library(camera SOURCES
  src/image_file_source.cpp
  src/simulated_camera.cpp
)
target_link_libraries(zenith_camera
  PUBLIC zenith::core opencv_core
  PRIVATE opencv_imgcodecs opencv_imgproc)
