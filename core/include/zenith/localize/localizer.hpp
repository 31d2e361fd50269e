// Robot pose from detected landmarks (LANDMARK.md, "Pose from one landmark").
//
// Two estimators share one model. The planar model is the seed paper's: one landmark,
// camera level, height from the map. The joint estimate minimises the reprojection error
// of every dot of every landmark in view over the robot base pose (x, y, yaw, and roll
// and pitch when the geometry or an IMU fixes them), by Gauss-Newton from the planar
// guess; a landmark that disagrees with the others is dropped and reported. The
// covariance over (x, y, yaw) comes from the same Jacobian and the pixel noise.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "zenith/camera_model/camera_model.hpp"
#include "zenith/detect/detector.hpp"
#include "zenith/geometry/robot_config.hpp"
#include "zenith/map/landmark_map.hpp"

namespace zenith::localize {

struct LocalizerOptions {
  // Standard deviation of a dot centroid, per axis, in pixels; scales the covariance.
  // The default is the detector's measured error at 2 DN image noise (0.044 px RMS in 2-D
  // over the render-then-detect sweeps, 0.031 px per axis); raise it for noisier images.
  double dot_sigma_px = 0.031;
  // Tilt (roll, pitch) is estimated when at least this many landmarks are in view, or
  // when one landmark spans at least tilt_min_pitch_px per cell. Otherwise, without an
  // IMU, the camera is taken as level.
  int tilt_min_landmarks = 2;
  double tilt_min_pitch_px = 25.0;
  // Floors are nearly level: a Gaussian prior on roll and pitch with this standard
  // deviation keeps badly observed tilt (landmarks on one line) from trading against
  // position; well spread landmarks override it.
  double tilt_prior_sigma_rad = 0.035;
  // If the fitted tilt is this uncertain (standard deviation), the geometry does not
  // carry it and the camera is taken as level instead: at 2.5 m, 0.001 rad is 2.5 mm.
  double tilt_max_std_rad = 0.001;
  // A landmark whose dots have an RMS residual above this many dot_sigma_px after the
  // joint fit is dropped (with 3 or more landmarks, or 2 when one fits far worse).
  double outlier_sigma = 10.0;
  int max_iterations = 15;

  bool IsValid(std::string* why) const;
};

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

class Localizer {
 public:
  // Throws InputError when the options, map or camera are not valid.
  Localizer(LandmarkMap map, CameraModel camera, RobotConfig robot, LocalizerOptions options = {});

  // nullopt when no detection is a landmark of the map. `gravity_base` (optional) is the
  // measured gravity direction in the base frame (IMU); it fixes roll and pitch.
  std::optional<RobotPose> Locate(
      const std::vector<detect::Detection>& detections, std::int64_t time_ns,
      const std::optional<Eigen::Vector3d>& gravity_base = std::nullopt) const;

  // The seed paper's planar model for one detection: camera level, height from the map.
  std::optional<RobotPose> LocatePlanar(const detect::Detection& detection,
                                        std::int64_t time_ns) const;

  const LandmarkMap& map() const { return map_; }
  const CameraModel& camera() const { return camera_; }

 private:
  LandmarkMap map_;
  CameraModel camera_;
  RobotConfig robot_;
  LocalizerOptions options_;
};

}  // namespace zenith::localize
