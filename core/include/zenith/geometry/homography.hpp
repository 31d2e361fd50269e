// Plane-to-plane homographies by the normalised DLT (Hartley's normalisation).
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <vector>

namespace zenith {

// H with dst ~ H * [src; 1], from at least 4 correspondences (no three collinear).
// nullopt when the points are degenerate. Least squares in the algebraic sense.
std::optional<Eigen::Matrix3d> FitHomography(const std::vector<Eigen::Vector2d>& src,
                                             const std::vector<Eigen::Vector2d>& dst);

inline Eigen::Vector2d ApplyHomography(const Eigen::Matrix3d& H, const Eigen::Vector2d& p) {
  const Eigen::Vector3d q = H * p.homogeneous();
  return q.hnormalized();
}

}  // namespace zenith
