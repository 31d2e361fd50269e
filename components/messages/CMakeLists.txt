# zenith::messages: core types <-> the DDS samples of idl/ (the one place that knows both).
zenith_library(messages SOURCES src/messages.cpp)
target_link_libraries(zenith_messages PUBLIC zenith::core zenith::dds opencv_core PRIVATE opencv_imgproc opencv_imgcodecs)
