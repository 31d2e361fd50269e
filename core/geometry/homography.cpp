#include "zenith/geometry/homography.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace zenith {

namespace {

// Similarity that moves the centroid to the origin and the mean distance to sqrt(2).
Eigen::Matrix3d NormalisingTransform(const std::vector<Eigen::Vector2d>& points) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  double spread = 0.0;
  for (const auto& p : points) spread += (p - mean).norm();
  spread /= static_cast<double>(points.size());
  const double s = spread > 0.0 ? std::sqrt(2.0) / spread : 1.0;
  Eigen::Matrix3d T;
  T << s, 0, -s * mean.x(), 0, s, -s * mean.y(), 0, 0, 1;
  return T;
}

}  // namespace

std::optional<Eigen::Matrix3d> FitHomography(const std::vector<Eigen::Vector2d>& src,
                                             const std::vector<Eigen::Vector2d>& dst) {
  const std::size_t n = src.size();
  if (n < 4 || dst.size() != n) return std::nullopt;
  const Eigen::Matrix3d Ts = NormalisingTransform(src), Td = NormalisingTransform(dst);
  Eigen::MatrixXd A(2 * n, 9);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d m = Ts * src[i].homogeneous();
    const Eigen::Vector3d d = Td * dst[i].homogeneous();
    const double u = d.x() / d.z(), v = d.y() / d.z();
    A.row(2 * i) << m.transpose(), 0, 0, 0, -u * m.transpose();
    A.row(2 * i + 1) << 0, 0, 0, m.transpose(), -v * m.transpose();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const Eigen::VectorXd& sv = svd.singularValues();
  // Rank below 8: the points do not determine a homography.
  if (sv(7) <= 1e-10 * sv(0)) return std::nullopt;
  const Eigen::VectorXd h = svd.matrixV().col(8);
  Eigen::Matrix3d Hn;
  Hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  Eigen::Matrix3d H = Td.inverse() * Hn * Ts;
  if (std::abs(H(2, 2)) < 1e-15) return std::nullopt;
  H /= H(2, 2);
  if (!H.allFinite()) return std::nullopt;
  return H;
}

bool DeterminesHomography(const std::vector<Eigen::Vector2d>& points) {
  const std::size_t n = points.size();
  if (n < 4) return false;
  const double scale = (points[0] - points[1]).norm() + 1e-12;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const Eigen::Vector2d d = points[j] - points[i];
      if (d.norm() < 1e-9 * scale) continue;
      std::size_t on_line = 0;
      for (std::size_t k = 0; k < n; ++k) {
        const Eigen::Vector2d e = points[k] - points[i];
        if (std::abs(d.x() * e.y() - d.y() * e.x()) <= 1e-6 * d.norm() * scale) ++on_line;
      }
      if (on_line + 1 >= n) return false;
    }
  }
  return true;
}

std::optional<Eigen::Matrix3d> FitAffine(const std::vector<Eigen::Vector2d>& src,
                                         const std::vector<Eigen::Vector2d>& dst) {
  const std::size_t n = src.size();
  if (n < 3 || dst.size() != n) return std::nullopt;
  Eigen::MatrixXd A(n, 3);
  Eigen::MatrixXd B(n, 2);
  for (std::size_t i = 0; i < n; ++i) {
    A.row(i) << src[i].x(), src[i].y(), 1.0;
    B.row(i) = dst[i].transpose();
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  if (qr.rank() < 3) return std::nullopt;
  const Eigen::MatrixXd X = qr.solve(B);  // 3 x 2
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  H.topRows<2>() = X.transpose();
  return H;
}

std::optional<Eigen::Matrix3d> FitProjectiveOrAffine(const std::vector<Eigen::Vector2d>& src,
                                                     const std::vector<Eigen::Vector2d>& dst) {
  if (DeterminesHomography(src)) {
    if (auto H = FitHomography(src, dst)) return H;
  }
  return FitAffine(src, dst);
}

}  // namespace zenith
