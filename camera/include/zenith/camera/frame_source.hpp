// Frame sources: one interface over cameras (Aravis, aravis_source.hpp), simulated cameras
// (simulated_camera.hpp) and image files (image_file_source.hpp).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace zenith::camera {

struct Frame {
  cv::Mat image;                      // CV_8UC1 or CV_16UC1
  std::uint64_t sequence = 0;         // counts from 0 per source
  std::uint64_t device_frame_id = 0;  // the camera's frame counter (gaps: frames lost)
  std::int64_t device_time_ns = 0;    // camera clock (0 when the source has none)
  std::int64_t host_time_ns = 0;      // CLOCK_REALTIME when the frame was available
  std::string origin;                 // file name, camera id, ...
  // Simulated sources only: where the robot base really was (ground truth).
  std::optional<Eigen::Isometry3d> T_world_base_truth;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The next frame, or nullopt when there is none: the source has ended (Ended()), or a
  // live camera had no frame within its timeout (call again). Throws InputError on a
  // frame that cannot be read (the source stays usable).
  virtual std::optional<Frame> Next() = 0;
  // True once a finite source (files, a trajectory) has given its last frame.
  virtual bool Ended() const = 0;
  virtual std::string Describe() const = 0;
};

}  // namespace zenith::camera
