# zenith::dds: RAII over the Cyclone DDS C API; DDS Security from ROS 2's environment.
zenith_library(dds SOURCES src/dds.cpp src/ros_graph.cpp src/security.cpp src/topic_watcher.cpp)
target_link_libraries(zenith_dds PUBLIC CycloneDDS::ddsc zenith::idl PRIVATE zenith::security)
# Cyclone's builtin security plugins (Debian keeps them in the package's own folder).
find_library(ZENITH_DDS_SECURITY_AUTH NAMES dds_security_auth
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian REQUIRED)
get_filename_component(ZENITH_DDS_SECURITY_PLUGIN_DIR ${ZENITH_DDS_SECURITY_AUTH} DIRECTORY)
target_compile_definitions(zenith_dds PRIVATE
  ZENITH_DDS_SECURITY_PLUGIN_DIR="${ZENITH_DDS_SECURITY_PLUGIN_DIR}")
