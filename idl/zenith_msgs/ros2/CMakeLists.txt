# ROS 2 package for Zenith's own message types: build it in a ROS 2 workspace
# (colcon build) and ROS 2 nodes read Zenith's topics with no bridge. The layouts match
# ../*.idl field for field (checked by Zenith's test suite).
cmake_minimum_required(VERSION 3.8)
project(zenith_msgs)
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
rosidl_generate_interfaces(${PROJECT_NAME}
  msg/Pose.msg msg/LandmarkType.msg msg/Landmark.msg msg/LandmarkMap.msg
  msg/DotObservation.msg msg/LandmarkObservation.msg msg/LandmarkObservations.msg msg/Image.msg
  msg/CalibrationRequest.msg msg/CalibrationResult.msg msg/LifecycleCommand.msg msg/ComponentState.msg
  DEPENDENCIES std_msgs)
ament_package()
