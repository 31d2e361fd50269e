// Between core's types and the DDS samples of idl/: the only place that knows both.
//
// Outgoing samples are classes that own the storage their C struct points into (strings,
// sequences), so `get()` can be written as is; they are not copyable. Incoming samples
// are parsed into core types and checked: a malformed sample (null strings, a wrong
// length, non-finite numbers) is an InputError that says what is wrong, never a crash.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "zenith/camera_model/camera_model.hpp"
#include "zenith/dds/types.hpp"
#include "zenith/detect/detection.hpp"
#include "zenith/landmark/landmark_map.hpp"
#include "zenith/localize/robot_pose.hpp"
#include "zenith/map/frame_observation.hpp"

namespace zenith::messages {

// Nanoseconds since the epoch <-> builtin_interfaces/Time.
builtin_interfaces_msg_dds__Time_ ToStamp(std::int64_t time_ns);
std::int64_t FromStamp(const builtin_interfaces_msg_dds__Time_& stamp);
std::int64_t NowNs();  // CLOCK_REALTIME
// A string field of a received sample; an empty string when the sender left it null.
inline std::string Text(const char* s) { return s ? s : ""; }

class NonCopyable {
 public:
  NonCopyable() = default;
  NonCopyable(const NonCopyable&) = delete;
  NonCopyable& operator=(const NonCopyable&) = delete;
};

// --- LandmarkMap ----------------------------------------------------------------------
class MapMessage : NonCopyable {
 public:
  MapMessage(const LandmarkMap& map, const std::string& map_id, std::uint32_t version,
             std::int64_t time_ns, bool replace = false);
  const zenith_msgs_msg_dds__LandmarkMap_& get() const { return msg_; }

 private:
  LandmarkMap map_;  // owns the strings
  std::string map_id_;
  std::vector<std::string> type_names_;
  std::vector<zenith_msgs_msg_dds__LandmarkType_> types_;
  std::vector<zenith_msgs_msg_dds__Landmark_> landmarks_;
  zenith_msgs_msg_dds__LandmarkMap_ msg_{};
};
// Throws InputError when the sample is not a valid map.
LandmarkMap ParseMap(const zenith_msgs_msg_dds__LandmarkMap_& msg);

// --- Pose -----------------------------------------------------------------------------
struct PoseFrames {
  std::string map_frame = "map";
  std::string base_frame = "base_link";
};

// A Pose sample read back: the base's pose, tilt, covariance and landmarks;
// T_world_camera follows from the mount (`T_base_camera`). Throws InputError for
// non-finite values.
localize::RobotPose ParsePose(const zenith_msgs_msg_dds__Pose_& msg,
                              const Eigen::Isometry3d& T_base_camera);

class PoseMessage : NonCopyable {
 public:
  PoseMessage(const localize::RobotPose& pose, const PoseFrames& frames, std::uint32_t map_version);
  const zenith_msgs_msg_dds__Pose_& get() const { return msg_; }

 private:
  PoseFrames frames_;
  std::vector<std::uint16_t> used_, rejected_;
  zenith_msgs_msg_dds__Pose_ msg_{};
};

// geometry_msgs/PoseWithCovarianceStamped: the full 3-D pose of the base, covariance over
// (x, y, z, roll, pitch, yaw) with x, y, yaw from the estimate and z, roll, pitch marked
// as not estimated (a large variance), as ROS 2 planar localizers do.
class RosPoseMessage : NonCopyable {
 public:
  RosPoseMessage(const localize::RobotPose& pose, const PoseFrames& frames);
  const geometry_msgs_msg_dds__PoseWithCovarianceStamped_& get() const { return msg_; }

 private:
  PoseFrames frames_;
  geometry_msgs_msg_dds__PoseWithCovarianceStamped_ msg_{};
};

// tf2_msgs/TFMessage with one transform: map -> base_link.
class TfMessage : NonCopyable {
 public:
  TfMessage(const localize::RobotPose& pose, const PoseFrames& frames);
  // One transform: parent -> child (T_parent_child), e.g. base_link -> camera for tf_static.
  TfMessage(const Eigen::Isometry3d& T_parent_child, std::int64_t time_ns,
            const std::string& parent_frame, const std::string& child_frame);
  const tf2_msgs_msg_dds__TFMessage_& get() const { return msg_; }

 private:
  std::string parent_frame_, child_frame_;
  geometry_msgs_msg_dds__TransformStamped_ transform_{};
  tf2_msgs_msg_dds__TFMessage_ msg_{};
};

// The transform parent -> child (T_parent_child) in a TFMessage, e.g. the camera mount
// base_link -> camera on tf_static; nullopt when the message has no such transform.
// Throws InputError naming `source` for one that is not a rigid transform (a value not
// finite, a quaternion far from unit length).
std::optional<Eigen::Isometry3d> ParseTransform(const tf2_msgs_msg_dds__TFMessage_& msg,
                                                const std::string& parent_frame,
                                                const std::string& child_frame,
                                                const std::string& source);

// --- LandmarkObservations ---------------------------------------------------------------
class ObservationsMessage : NonCopyable {
 public:
  ObservationsMessage(const std::vector<detect::Detection>& detections, std::int64_t time_ns,
                      std::uint64_t frame_sequence, const std::string& camera_frame);
  const zenith_msgs_msg_dds__LandmarkObservations_& get() const { return msg_; }

 private:
  std::vector<detect::Detection> detections_;  // owns the type strings
  std::string camera_frame_;
  std::vector<std::vector<zenith_msgs_msg_dds__DotObservation_>> dots_;
  std::vector<zenith_msgs_msg_dds__LandmarkObservation_> landmarks_;
  zenith_msgs_msg_dds__LandmarkObservations_ msg_{};
};
// The most landmarks one frame's observations may hold (a ceiling camera sees tens).
inline constexpr std::uint32_t kMaxObservationsPerFrame = 256;
// Throws InputError on a malformed sample (more than kMaxObservationsPerFrame landmarks,
// cell out of range, non-finite pixel, ...).
map::FrameObservation ParseObservations(const zenith_msgs_msg_dds__LandmarkObservations_& msg);

// --- Image ----------------------------------------------------------------------------
// Points at the image's pixels (no copy); the image must outlive the message.
class ImageMessage : NonCopyable {
 public:
  ImageMessage(const cv::Mat& image, std::uint64_t sequence, std::int64_t device_time_ns,
               std::int64_t time_ns, const std::string& camera_frame);
  const zenith_msgs_msg_dds__Image_& get() const { return msg_; }

 private:
  cv::Mat image_;  // continuous
  std::string camera_frame_;
  zenith_msgs_msg_dds__Image_ msg_{};
};
// A copy of the pixels as CV_8UC1 or CV_16UC1; InputError when sizes and data disagree.
cv::Mat ParseImage(const zenith_msgs_msg_dds__Image_& msg);

// sensor_msgs/Image: mono8 (CV_8UC1), mono16 (CV_16UC1, little-endian) or bgr8 (CV_8UC3),
// for ROS 2 tools (rviz2, rqt_image_view, image_pipeline). Points at the pixels (no copy);
// the image must outlive it.
class RosImageMessage : NonCopyable {
 public:
  RosImageMessage(const cv::Mat& image, std::int64_t time_ns, const std::string& frame_id);
  const sensor_msgs_msg_dds__Image_& get() const { return msg_; }

 private:
  cv::Mat image_;  // continuous
  std::string frame_id_, encoding_;
  sensor_msgs_msg_dds__Image_ msg_{};
};

// sensor_msgs/CompressedImage: the image as JPEG, in image_transport's format string
// ("bgr8; jpeg compressed bgr8", or mono8), for rqt_image_view's compressed transport and
// monitors across a network. Holds its bytes.
class RosCompressedImageMessage : NonCopyable {
 public:
  RosCompressedImageMessage(const cv::Mat& image, int jpeg_quality, std::int64_t time_ns,
                            const std::string& frame_id);
  const sensor_msgs_msg_dds__CompressedImage_& get() const { return msg_; }

 private:
  std::vector<unsigned char> jpeg_;
  std::string frame_id_, format_;
  sensor_msgs_msg_dds__CompressedImage_ msg_{};
};
// The JPEG bytes of a sensor_msgs/CompressedImage, as sent; InputError, naming the format,
// when the format does not say jpeg or the bytes do not start as a JPEG does.
std::string RosCompressedJpeg(const sensor_msgs_msg_dds__CompressedImage_& msg);

// sensor_msgs/CameraInfo of a camera model (K, D, R = I, P = [K | 0]: an unrectified
// monocular camera), as ROS 2 camera drivers publish it beside image_raw. Without a
// model, the uncalibrated message of ROS's convention: size only, K all zero.
class CameraInfoMessage : NonCopyable {
 public:
  CameraInfoMessage(const std::optional<CameraModel>& camera, int width_px, int height_px,
                    std::int64_t time_ns, const std::string& frame_id);
  const sensor_msgs_msg_dds__CameraInfo_& get() const { return msg_; }

 private:
  std::string frame_id_, distortion_model_;
  std::vector<double> d_;
  sensor_msgs_msg_dds__CameraInfo_ msg_{};
};

// The grey frame of a sensor_msgs/Image from a ROS 2 camera driver: mono8 / 8UC1 and
// mono16 / 16UC1 (either byte order) as they are; bgr8, rgb8, bgra8, rgba8 and the 8-bit
// Bayer encodings converted to grey (a copy). InputError, naming the encoding or the
// size, for anything else: an unknown encoding, a step or data length that does not fit.
cv::Mat ParseRosImage(const sensor_msgs_msg_dds__Image_& msg);

// The camera model a CameraInfo carries; InputError (naming `source`) when it is not a
// usable model (uncalibrated: K all zero; unknown distortion model; sizes out of range).
CameraModel ParseCameraInfo(const sensor_msgs_msg_dds__CameraInfo_& msg, const std::string& source);

// --- Calibration ------------------------------------------------------------------------
struct CalibrationRequest {
  std::uint64_t request_id = 0;
  std::string command;  // start, capture, finish, cancel
  std::string pattern;
  int rows = 0, cols = 0;
  double square_m = 0.0;
  int views = 0;
  bool fix_aspect = false, k3 = false;
};
// Copies the fields; says nothing about their validity (the calibration component does).
CalibrationRequest ParseCalibrationRequest(const zenith_msgs_msg_dds__CalibrationRequest_& msg);

struct CalibrationOutcome {
  std::uint64_t request_id = 0;
  bool ok = false;
  std::string error;
  int views_used = 0;
  double rms_px = 0.0;
  CameraModel camera;  // when ok
  std::string calibration_file;
};
// The camera model of a successful calibration result, from its content (k, d, model,
// size); InputError when the result is not ok or the model is unusable.
CameraModel ParseCalibrationResultCamera(const zenith_msgs_msg_dds__CalibrationResult_& msg);

class CalibrationResultMessage : NonCopyable {
 public:
  explicit CalibrationResultMessage(const CalibrationOutcome& outcome);
  const zenith_msgs_msg_dds__CalibrationResult_& get() const { return msg_; }

 private:
  CalibrationOutcome outcome_;
  std::vector<double> d_;
  std::string model_;
  zenith_msgs_msg_dds__CalibrationResult_ msg_{};
};

}  // namespace zenith::messages
