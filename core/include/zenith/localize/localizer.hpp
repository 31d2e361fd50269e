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
#include "zenith/detect/detection.hpp"
#include "zenith/geometry/robot_config.hpp"
#include "zenith/landmark/landmark_map.hpp"
#include "zenith/localize/robot_pose.hpp"

namespace zenith::localize {

struct LocalizerOptions {
  // Standard deviation of a dot centroid, per axis, in pixels; scales the covariance.
  // A detection with its own (Detection::dot_sigma_px) has its dots weighed by it.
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

// How one Locate went.
struct LocateSummary {
  enum class Tilt {
    kLevel,          // too few or too small landmarks: the camera taken as level
    kFromImu,        // roll and pitch from the gravity vector given
    kEstimated,      // fitted with the pose
    kNotObservable,  // tried, but the landmarks in view do not fix it: level
  };
  Tilt tilt = Tilt::kLevel;
  int iterations = 0;      // Gauss-Newton steps over every solve
  bool converged = false;  // the last solve's step fell below 1e-10 within max_iterations
  std::vector<int> landmarks_rejected;  // dropped for disagreeing with the others
};

class Localizer {
 public:
  // Throws InputError when the options, map or camera are not valid.
  Localizer(LandmarkMap map, CameraModel camera, RobotConfig robot, LocalizerOptions options = {});

  // nullopt when no detection is a landmark of the map. `gravity_base` (optional) is the
  // measured gravity direction in the base frame (IMU); it fixes roll and pitch.
  // With `summary`, how the fit went (as Ceres' Solve reports).
  std::optional<RobotPose> Locate(const std::vector<detect::Detection>& detections,
                                  std::int64_t time_ns,
                                  const std::optional<Eigen::Vector3d>& gravity_base = std::nullopt,
                                  LocateSummary* summary = nullptr) const;

  // The seed paper's planar model for one detection: camera level, height from the map.
  std::optional<RobotPose> LocatePlanar(const detect::Detection& detection,
                                        std::int64_t time_ns) const;

  // Adds a landmark to the map located against (a map growing as it is built). Throws
  // InputError when its ID is in the map already or it is not valid there.
  void AddLandmark(const MapLandmark& landmark);

  const LandmarkMap& map() const { return map_; }
  const CameraModel& camera() const { return camera_; }
  // The largest radius, in normalized undistorted coordinates, of a ray into the image:
  // farther out, a lens model's polynomial may fold a point back into the image.
  double image_radius_normalized() const { return image_radius_normalized_; }

 private:
  LandmarkMap map_;
  CameraModel camera_;
  RobotConfig robot_;
  LocalizerOptions options_;
  double image_radius_normalized_ = 0.0;  // from camera_, set by the constructor
};

}  // namespace zenith::localize
