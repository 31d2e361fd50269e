# zenith::dds: RAII over the Cyclone DDS C API.
zenith_library(dds SOURCES src/dds.cpp src/ros_graph.cpp)
target_link_libraries(zenith_dds PUBLIC CycloneDDS::ddsc zenith::idl)
