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

// True when the points fix a homography: at least 4 of them, no line through all but
// one (then 4 of them are in general position).
bool DeterminesHomography(const std::vector<Eigen::Vector2d>& points);

// Least-squares affine map dst ~ A * [src; 1] as a 3x3 matrix with last row (0, 0, 1),
// from at least 3 non-collinear correspondences.
std::optional<Eigen::Matrix3d> FitAffine(const std::vector<Eigen::Vector2d>& src,
                                         const std::vector<Eigen::Vector2d>& dst);
// The same over n points in arrays (no allocation, for hot loops).
std::optional<Eigen::Matrix3d> FitAffine(const Eigen::Vector2d* src, const Eigen::Vector2d* dst,
                                         std::size_t n);

// FitHomography where the points determine one, FitAffine otherwise.
std::optional<Eigen::Matrix3d> FitProjectiveOrAffine(const std::vector<Eigen::Vector2d>& src,
                                                     const std::vector<Eigen::Vector2d>& dst);

inline Eigen::Vector2d ApplyHomography(const Eigen::Matrix3d& H, const Eigen::Vector2d& p) {
  // Written out: Eigen's homogeneous product is an out-of-line call in every user.
  const double x = H(0, 0) * p.x() + H(0, 1) * p.y() + H(0, 2);
  const double y = H(1, 0) * p.x() + H(1, 1) * p.y() + H(1, 2);
  const double w = H(2, 0) * p.x() + H(2, 1) * p.y() + H(2, 2);
  return {x / w, y / w};
}

}  // namespace zenith
