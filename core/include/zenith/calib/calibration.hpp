// Camera calibration from views of a planar target: Zhang's method (the seed paper's
// eqs. 13-19: normalised DLT homographies refined on the reprojection error, the
// constraints on B = A^-T A^-1 solved for the intrinsics, extrinsics from the
// homographies), then Levenberg-Marquardt over all views jointly with Ceres: intrinsics,
// plumb_bob or rational distortion, and one pose per view (eq. 24).
#pragma once

#include <Eigen/Geometry>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "zenith/calib/board.hpp"
#include "zenith/camera_model/camera_model.hpp"

namespace zenith::calib {

struct CalibrationOptions {
  // Keep fx / fy = 1 (square pixels), as OpenCV's CALIB_FIX_ASPECT_RATIO with a unit guess.
  bool fix_aspect_ratio = false;
  bool estimate_skew = false;        // most sensors have none; estimating it costs stability
  bool fix_principal_point = false;  // at the image centre
  bool estimate_tangential = true;   // p1, p2
  bool estimate_k3 = false;          // sixth-order radial term; wide lenses need it
  bool rational = false;             // k4..k6 (rational_polynomial model); implies k3
  // Huber loss scale in pixels; 0 uses plain least squares.
  double huber_px = 0.0;
  // After a first solve, corners whose residual exceeds this many RMS are dropped and the
  // problem solved again; views with fewer than half their corners left are dropped. 0 off.
  double outlier_rms_factor = 0.0;
  int max_iterations = 200;
  // Parameter standard deviations from the covariance of the solution.
  bool compute_covariance = true;

  bool IsValid(std::string* why) const;
};

struct ViewReport {
  std::string name;
  Eigen::Isometry3d T_camera_board = Eigen::Isometry3d::Identity();
  double rms_px = 0.0;
  int points = 0;
  bool used = true;
};

struct CalibrationSummary {
  int iterations = 0;
  double initial_cost = 0.0;  // Ceres cost: half the sum of squared residuals (px^2)
  double final_cost = 0.0;
  double initial_rms_px = 0.0;  // after the closed-form initialisation
  double rms_px = 0.0;          // sqrt(sum |r|^2 / points), as cv::calibrateCamera reports
  int views_used = 0;
  int points_used = 0;
  int outliers_removed = 0;
  std::string termination;  // Ceres' reason
  double solve_seconds = 0.0;

  std::string BriefReport() const;
  std::string FullReport() const;
};

struct CalibrationResult {
  CameraModel camera;
  // Standard deviations by name: fx, fy, cx, cy, skew, k1, k2, p1, p2, k3, ... (estimated
  // parameters only).
  std::map<std::string, double> std_dev;
  std::vector<ViewReport> views;
  CalibrationSummary summary;
};

// Throws InputError when fewer than three views are usable, when a view's point count
// does not match the board, or when the views are degenerate (e.g. all parallel).
CalibrationResult Calibrate(const Board& board, const std::vector<View>& views, int width_px,
                            int height_px, const CalibrationOptions& options);

// Writes the calibrated camera as ROS camera_info YAML, atomically, with the quality
// (rms_reprojection_error_px, num_views, calibration_date, standard_deviations) added.
void SaveCalibration(const CalibrationResult& result, const std::string& camera_name,
                     const std::string& path);

// The closed-form steps, exposed for tests.
// Homography target plane -> image, normalised DLT then refined on the reprojection error.
std::optional<Eigen::Matrix3d> EstimateViewHomography(const std::vector<Eigen::Vector3d>& object,
                                                      const std::vector<Eigen::Vector2d>& image_px);
// Intrinsic matrix A from three or more homographies (eqs. 14-19); nullopt if degenerate.
std::optional<Eigen::Matrix3d> IntrinsicsFromHomographies(
    const std::vector<Eigen::Matrix3d>& homographies, bool zero_skew);
// The fallback when the views do not fix the principal point well (too few or too
// similar tilts, noise): principal point at the image centre, no skew, only the focal
// lengths from the same constraints (fx = fy when `equal_focal`). nullopt when even
// those are not determined.
std::optional<Eigen::Matrix3d> FocalLengthsFromHomographies(
    const std::vector<Eigen::Matrix3d>& homographies, int width_px, int height_px,
    bool equal_focal);
// T_camera_board from A and H (eq. 19), rotation projected onto SO(3).
Eigen::Isometry3d PoseFromHomography(const Eigen::Matrix3d& A, const Eigen::Matrix3d& H);

}  // namespace zenith::calib
