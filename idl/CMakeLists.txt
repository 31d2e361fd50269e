# The DDS types: ROS 2's standard messages we publish alongside our own (field for field as
# ROS 2 defines them, in ROS 2's DDS naming pkg::msg::dds_::Type_), and zenith_msgs.
file(GLOB_RECURSE ZENITH_IDL_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.idl)
zenith_idl_library(idl BASE_DIR ${CMAKE_CURRENT_SOURCE_DIR} FILES ${ZENITH_IDL_FILES})
