// The reprojection residual of calibration (the seed paper's eq. 24), for Ceres: one
// target point through a view pose and the camera model's projection, minus its image.
#pragma once

#include <ceres/rotation.h>

#include <Eigen/Core>

#include "zenith/camera_model/projection.hpp"
#include "zenith/geometry/pose.hpp"

namespace zenith::calib {

// Residual in pixels of one target point seen in one view, the view's pose block being
// T_camera_board. With fix_aspect, fy = fx.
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
