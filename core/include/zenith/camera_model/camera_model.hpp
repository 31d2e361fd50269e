// Pinhole camera with OpenCV / ROS distortion models, and the ROS camera_info YAML file.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

namespace zenith {

enum class DistortionModel {
  kNone,                // no distortion coefficients
  kPlumbBob,            // k1 k2 p1 p2 k3
  kRationalPolynomial,  // k1 k2 p1 p2 k3 k4 k5 k6
};
const char* ToString(DistortionModel model);  // the ROS name ("plumb_bob", ...)

struct CameraModel {
  std::string name = "camera";
  int width_px = 0;
  int height_px = 0;
  double fx_px = 0.0;
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;
  double skew_px = 0.0;
  DistortionModel distortion_model = DistortionModel::kPlumbBob;
  // k1 k2 p1 p2 k3 k4 k5 k6 (OpenCV order); unused entries are zero.
  std::array<double, 8> distortion{};

  bool IsValid(std::string* why) const;

  // Normalized undistorted (x/z, y/z) -> normalized distorted coordinates.
  Eigen::Vector2d Distort(const Eigen::Vector2d& undistorted) const;
  // Normalized distorted -> pixel (applies K).
  Eigen::Vector2d NormalizedToPixel(const Eigen::Vector2d& distorted) const;
  Eigen::Vector2d PixelToNormalized(const Eigen::Vector2d& pixel) const;  // inverse of K
  // Point in the camera frame -> pixel; nullopt behind the camera.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& p_camera) const;
  // Pixel -> normalized undistorted coordinates (iterative inverse of Distort).
  Eigen::Vector2d Undistort(const Eigen::Vector2d& pixel) const;
  // Pixel -> the pixel an ideal distortion-free camera with the same K would see.
  Eigen::Vector2d UndistortPixel(const Eigen::Vector2d& pixel) const {
    return NormalizedToPixel(Undistort(pixel));
  }

  bool HasDistortion() const;
};

// The same projection (size, K, distortion), whatever the names.
bool SameProjection(const CameraModel& a, const CameraModel& b);

// A distortion-free camera of the given size and focal length, centred.
CameraModel MakeIdealCamera(int width_px, int height_px, double focal_px);

// A camera model from the fields of a ROS camera_info (K row-major, D, the model's ROS
// name; empty is plumb_bob), as a message carries them. Throws InputError naming `src` and
// what is wrong (K not of a camera, unknown model, too many coefficients, ...).
CameraModel MakeCameraModel(int width_px, int height_px, const std::array<double, 9>& K,
                            const std::vector<double>& D, const std::string& distortion_model,
                            const std::string& src);

// ROS camera_calibration_parsers YAML (FORMATS.md). Throws InputError naming the file,
// line and key. Extra keys (rms, standard deviations) are ignored on read.
CameraModel LoadCameraInfo(const std::string& path);
CameraModel ParseCameraInfo(const std::string& yaml_text, const std::string& source_name);
// `extra_yaml` is appended verbatim (optional keys such as rms_reprojection_error_px).
std::string SerializeCameraInfo(const CameraModel& camera, const std::string& extra_yaml = "");
void SaveCameraInfo(const CameraModel& camera, const std::string& path,
                    const std::string& extra_yaml = "");

}  // namespace zenith
