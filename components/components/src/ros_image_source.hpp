// Frames from a ROS 2 camera driver (camera_aravis2, usb_cam, v4l2_camera, ...): the
// camera component's `source: ros2`. Subscribes a sensor_msgs/Image topic with ROS 2's
// sensor-data QoS (or reliable); every sample becomes a grey frame stamped with the
// image's own stamp. A sample that cannot be a frame (encoding, size) is counted and
// described, never passed on. The driver's sensor_msgs/CameraInfo (its camera model) is
// read beside the images.
#pragma once

#include <mutex>
#include <string>
#include <vector>

#include "zenith/camera/frame_source.hpp"
#include "zenith/dds/types.hpp"
#include "zenith/io/error.hpp"
#include "zenith/messages/messages.hpp"

namespace zenith::components {

class RosImageSource final : public camera::FrameSource {
 public:
  // Best effort for camera_info: it matches a driver's writer of any reliability.
  RosImageSource(const dds::Participant& participant, const std::string& dds_topic, bool reliable,
                 const std::string& camera_info_dds_topic)
      : topic_(dds_topic),
        camera_info_topic_(camera_info_dds_topic),
        images_(participant, dds_topic,
                reliable ? dds::QosProfile::kSensorDataReliable : dds::QosProfile::kSensorData),
        camera_infos_(participant, camera_info_dds_topic, dds::QosProfile::kSensorData) {}

  // The driver's camera model, newest first; `changes` counts the models taken.
  std::optional<CameraModel> Camera(std::uint64_t* changes) const {
    std::lock_guard<std::mutex> lock(mutex_);
    if (changes) *changes = camera_changes_;
    return camera_;
  }

  // Waits up to 100 ms for images and returns the newest; nullopt when none came. Throws
  // InputError once for every sample that is not an image we can use (the source stays
  // usable, and a good frame taken with it is returned first).
  std::optional<camera::Frame> Next() override {
    if (!problems_.empty()) {
      const std::string problem = problems_.front();
      problems_.erase(problems_.begin());
      throw InputError(topic_ + ": " + problem);
    }
    if (!images_.Wait(std::chrono::milliseconds(100))) return std::nullopt;
    std::optional<camera::Frame> frame;
    images_.TakeEach(
        [&](const sensor_msgs_msg_dds__Image_& m, const dds_sample_info_t&) {
          try {
            camera::Frame f;
            f.image = messages::ParseRosImage(m);
            f.host_time_ns = messages::FromStamp(m.header.stamp);
            f.device_time_ns = f.host_time_ns;
            f.sequence = sequence_++;
            f.origin = topic_;
            frame = std::move(f);  // the newest wins: a busy localizer skips, never lags
          } catch (const InputError& e) {
            problems_.push_back(e.what());
          }
        },
        8);
    camera_infos_.TakeEach(
        [&](const sensor_msgs_msg_dds__CameraInfo_& m, const dds_sample_info_t&) {
          try {
            CameraModel camera = messages::ParseCameraInfo(m, camera_info_topic_);
            std::lock_guard<std::mutex> lock(mutex_);
            if (!camera_ || !SameProjection(*camera_, camera)) {
              camera_ = std::move(camera);
              ++camera_changes_;
            }
          } catch (const InputError& e) {
            problems_.push_back(e.what());
          }
        });
    if (!frame && !problems_.empty()) return Next();  // throws the first
    return frame;
  }
  bool Ended() const override { return false; }
  std::string Describe() const override { return "ROS 2 images on " + topic_; }

 private:
  std::string topic_, camera_info_topic_;
  dds::Subscriber<sensor_msgs_msg_dds__Image_> images_;
  dds::Subscriber<sensor_msgs_msg_dds__CameraInfo_> camera_infos_;
  mutable std::mutex mutex_;
  std::optional<CameraModel> camera_;
  std::uint64_t camera_changes_ = 0;
  std::uint64_t sequence_ = 0;
  std::vector<std::string> problems_;  // samples refused, not yet reported
};

}  // namespace zenith::components
