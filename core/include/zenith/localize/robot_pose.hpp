// What the localizer gives: the robot base's pose on the map for one frame, with its
// uncertainty and the landmarks it rests on.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace zenith::localize {

struct RobotPose {
  std::int64_t time_ns = 0;                    // the frame's timestamp, not the time of computation
  double x_m = 0.0, y_m = 0.0, yaw_rad = 0.0;  // base_link in the map frame
  double roll_rad = 0.0, pitch_rad = 0.0;      // estimated (or IMU) tilt of the base
  bool tilt_estimated = false;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // over x, y, yaw
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_world_base = Eigen::Isometry3d::Identity();
  std::vector<int> landmarks_used;
  std::vector<int> landmarks_rejected;  // disagreed with the others
  double rms_px = 0.0;                  // reprojection RMS of the dots used
};

}  // namespace zenith::localize
