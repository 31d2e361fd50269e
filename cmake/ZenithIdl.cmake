# zenith_idl_library(<name> BASE_DIR <dir> FILES <idl>...): compiles IDL with Cyclone's
# idlc at build time (generated code is never committed) into the static library
# zenith_<name> (alias zenith::<name>). Headers keep the IDL folder layout
# (e.g. "geometry_msgs/msg/Pose.h"); every type is @final, XCDR1-compatible, as ROS 2's
# middlewares expect.
function(zenith_idl_library name)
  cmake_parse_arguments(ARG "" "BASE_DIR" "FILES" ${ARGN})
  idlc_generate(TARGET zenith_${name}_generated BASE_DIR ${ARG_BASE_DIR} FILES ${ARG_FILES}
    INCLUDES ${ARG_BASE_DIR} DEFAULT_EXTENSIBILITY final)
  get_target_property(sources zenith_${name}_generated INTERFACE_SOURCES)
  add_library(zenith_${name} STATIC ${sources})
  add_library(zenith::${name} ALIAS zenith_${name})
  add_dependencies(zenith_${name} zenith_${name}_generated_generate)
  set_target_properties(zenith_${name} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON)
  target_include_directories(zenith_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/zenith/idl>)
  target_link_libraries(zenith_${name} PUBLIC CycloneDDS::ddsc)
  install(TARGETS zenith_${name} EXPORT zenithTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/zenith/idl
    FILES_MATCHING PATTERN "*.h" PATTERN "CMakeFiles" EXCLUDE)
endfunction()
