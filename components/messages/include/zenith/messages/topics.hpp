// Topic names (relative; dds::RosTopicName adds rt/ and the robot's namespace) and who
// publishes them. ARCHITECTURE.md, "DDS conventions".
#pragma once

namespace zenith::messages::topics {

// Per robot: rt/<namespace>/...
inline constexpr const char* kPose = "zenith/pose";  // Pose, LocalizerComponent
inline constexpr const char* kRosPose = "pose";      // PoseWithCovarianceStamped
inline constexpr const char* kTf = "tf";             // TFMessage map -> base_link
// TFMessage base_link -> camera (the mount), transient-local, LocalizerComponent.
inline constexpr const char* kTfStatic = "tf_static";
inline constexpr const char* kObservations = "zenith/observations";  // LandmarkObservations
inline constexpr const char* kImage = "zenith/image";                // Image, CameraComponent
// sensor_msgs/Image and sensor_msgs/CameraInfo (same stamp and frame), CameraComponent:
// what ROS 2 tools expect of a camera robot.
inline constexpr const char* kRosImage = "camera/image_raw";
inline constexpr const char* kCameraInfo = "camera/camera_info";
// sensor_msgs/Image (bgr8), LocalizerComponent with debug_image_rate_hz > 0: the
// commissioning overlay (zenith/detect/debug_overlay.hpp).
inline constexpr const char* kDebugImage = "zenith/debug_image";
// The same overlay as sensor_msgs/CompressedImage (JPEG), under image_transport's name for
// it: about a tenth of the bytes, for monitors across a network (the web monitor reads it).
inline constexpr const char* kDebugImageCompressed = "zenith/debug_image/compressed";
inline constexpr const char* kGroundTruth = "zenith/ground_truth";  // Pose, simulated cameras
inline constexpr const char* kCalibrationRequest = "zenith/calibration_request";
inline constexpr const char* kCalibrationResult = "zenith/calibration_result";
// Fleet-wide (no namespace): rt/zenith/landmark_map, LandmarkMap, MapperComponent,
// reliable + transient-local.
inline constexpr const char* kMap = "zenith/landmark_map";

}  // namespace zenith::messages::topics
