# A second DDS vendor as a ROS 2 user has it: a Fast DDS peer whose types come from ROS 2's
# message definitions through ROS 2's own tools, never from idl/:
#   .msg --(rosidl translate --to idl, ROS 2's adapter)--> .idl (+ an include guard)
#        --(fastddsgen -typeros2 -cs)--> C++ types named <pkg>::msg::dds_::<Type>_
# The standard messages' definitions are in test/data/ros2_msgs (as ROS 2 defines them),
# ours in idl/zenith_msgs/ros2/msg (the package we ship).
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(ROSIDL rosidl REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(ros2_idl_dir ${CMAKE_CURRENT_BINARY_DIR}/ros2_idl)
set(ros2_cpp_dir ${CMAKE_CURRENT_BINARY_DIR}/ros2_fastdds)
set(ros2_sources)

# Step 1 for each package: every msg/<Type>.msg to .idl with ROS 2's adapter.
set(packages builtin_interfaces std_msgs geometry_msgs sensor_msgs tf2_msgs rmw_dds_common
  diagnostic_msgs zenith_msgs)
set(all_idls)
foreach(package ${packages})
  set(dir ${PROJECT_SOURCE_DIR}/test/data/ros2_msgs/${package})
  if(package STREQUAL zenith_msgs)
    set(dir ${PROJECT_SOURCE_DIR}/idl/zenith_msgs/ros2)
  endif()
  file(GLOB msgs RELATIVE ${dir} CONFIGURE_DEPENDS ${dir}/msg/*.msg)
  set(interfaces)
  set(msg_paths)
  set(${package}_types)
  set(${package}_idls)
  foreach(msg ${msgs})
    get_filename_component(type ${msg} NAME_WE)
    list(APPEND ${package}_types ${type})
    list(APPEND interfaces ${dir}:${msg})
    list(APPEND msg_paths ${dir}/${msg})
    list(APPEND ${package}_idls ${ros2_idl_dir}/${package}/msg/${type}.idl)
  endforeach()
  add_custom_command(OUTPUT ${${package}_idls}
    COMMAND ${ROSIDL} translate --to idl -o ${ros2_idl_dir}/${package} ${package} ${interfaces}
      > /dev/null
    COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/guard_idl.py ${${package}_idls}
    DEPENDS ${msg_paths} ${CMAKE_CURRENT_SOURCE_DIR}/guard_idl.py
    COMMENT "rosidl translate ${package} (ROS 2 .msg -> .idl)" VERBATIM)
  list(APPEND all_idls ${${package}_idls})
endforeach()

# Step 2: C++ types for Fast DDS from the .idl (after every package's, for the includes).
# One fastddsgen at a time: two at once crashed once in a clean-clone CI build (a
# NullPointerException parsing geometry_msgs while sensor_msgs and tf2_msgs ran).
set_property(GLOBAL APPEND PROPERTY JOB_POOLS fastddsgen=1)
foreach(package ${packages})
  set(outputs)
  foreach(type ${${package}_types})
    foreach(suffix .cxx .h PubSubTypes.cxx PubSubTypes.h)
      list(APPEND outputs ${ros2_cpp_dir}/${package}/msg/${type}${suffix})
    endforeach()
  endforeach()
  add_custom_command(OUTPUT ${outputs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${ros2_cpp_dir}/${package}/msg
    COMMAND ${FASTDDSGEN} -typeros2 -cs -replace -I ${ros2_idl_dir} -d ${ros2_cpp_dir}/${package}/msg
      ${${package}_idls} > /dev/null
    DEPENDS ${all_idls}
    JOB_POOL fastddsgen
    COMMENT "fastddsgen -typeros2 ${package}" VERBATIM)
  list(FILTER outputs INCLUDE REGEX "\\.cxx$")
  list(APPEND ros2_sources ${outputs})
endforeach()

# Generated code, not ours: built without our warnings.
add_library(ros2_fastdds_types STATIC ${ros2_sources})
target_include_directories(ros2_fastdds_types SYSTEM PUBLIC ${ros2_cpp_dir})
target_link_libraries(ros2_fastdds_types PUBLIC fastrtps fastcdr)
set_target_properties(ros2_fastdds_types PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(fastdds_peer fastdds_peer.cpp)
target_link_libraries(fastdds_peer PRIVATE ros2_fastdds_types)
zenith_target_defaults(fastdds_peer)

add_test(NAME fastdds_interop_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fastdds_interop_test.sh
  ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(fastdds_interop_test PROPERTIES LABELS integration TIMEOUT 240)

add_test(NAME fastdds_security_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fastdds_security_test.sh
  ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(fastdds_security_test PROPERTIES LABELS integration TIMEOUT 240)
