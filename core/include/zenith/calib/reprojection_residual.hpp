// The reprojection residual of calibration (the seed paper's eq. 24), for Ceres: one
// target point through intrinsics, distortion and a view pose, minus its image.
#pragma once

#include <ceres/rotation.h>

#include <Eigen/Core>

namespace zenith::calib {

// Layout of the intrinsics block.
enum Intrinsic { kFx, kFy, kCx, kCy, kSkew, kIntrinsicCount };
// Distortion block: k1 k2 p1 p2 k3 k4 k5 k6 (OpenCV order; rational when k4..k6 != 0).
constexpr int kDistortionCount = 8;
// Pose block: angle-axis rotation, then translation; T_camera_board.
constexpr int kPoseCount = 6;

// A camera-frame point through the pinhole and the OpenCV distortion model (plumb_bob,
// or rational when k4..k6 are non-zero) to pixels; fy is taken equal to fx when
// same_focal. Shared by calibration and map optimisation.
template <typename T>
void ProjectToPixel(const T* intrinsics, const T* d, const T* p, bool same_focal, T* pixel) {
  const T xn = p[0] / p[2], yn = p[1] / p[2];
  const T r2 = xn * xn + yn * yn, r4 = r2 * r2, r6 = r4 * r2;
  const T radial =
      (T(1) + d[0] * r2 + d[1] * r4 + d[4] * r6) / (T(1) + d[5] * r2 + d[6] * r4 + d[7] * r6);
  const T xd = xn * radial + T(2) * d[2] * xn * yn + d[3] * (r2 + T(2) * xn * xn);
  const T yd = yn * radial + d[2] * (r2 + T(2) * yn * yn) + T(2) * d[3] * xn * yn;
  const T fy = same_focal ? intrinsics[kFx] : intrinsics[kFy];
  pixel[0] = intrinsics[kFx] * xd + intrinsics[kSkew] * yd + intrinsics[kCx];
  pixel[1] = fy * yd + intrinsics[kCy];
}

// Residual in pixels of one target point seen in one view. With fix_aspect, fy = fx.
struct ReprojectionResidual {
  ReprojectionResidual(const Eigen::Vector3d& object, const Eigen::Vector2d& image, bool same_focal)
      : X(object), x(image), fix_aspect(same_focal) {}

  template <typename T>
  bool operator()(const T* intrinsics, const T* d, const T* pose, T* r) const {
    const T point[3] = {T(X.x()), T(X.y()), T(X.z())};
    T p[3];
    ceres::AngleAxisRotatePoint(pose, point, p);
    p[0] += pose[3];
    p[1] += pose[4];
    p[2] += pose[5];
    T pixel[2];
    ProjectToPixel(intrinsics, d, p, fix_aspect, pixel);
    r[0] = pixel[0] - x.x();
    r[1] = pixel[1] - x.y();
    return true;
  }

  Eigen::Vector3d X;
  Eigen::Vector2d x;
  bool fix_aspect;
};

}  // namespace zenith::calib
