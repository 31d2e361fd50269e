#include "zenith/geometry/homography.hpp"

#include <Eigen/Dense>
#include <algorithm>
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
  // In normalised coordinates both centroids are at the origin, and a homography between
  // real views never sends the source centroid to infinity: h33 is far from 0 and may be
  // fixed to 1. The other eight follow from the normal equations of the 2n DLT rows
  // (inhomogeneous DLT), with p = (x, y, 1) a normalised source point and (u, v) its
  // normalised image:
  //   (p, 0, -u (x, y)) h = u  and  (0, p, -v (x, y)) h = v.
  // Their 8x8 matrix has the blocks [M 0 -U; 0 M -V; -U' -V' Q], with M = sum p p',
  // U = sum u p (x, y), V = sum v p (x, y) and Q = sum (u^2 + v^2) (x, y)' (x, y): the two
  // affine rows eliminate through the one 3x3 M, leaving a 2x2 system for (h7, h8).
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  Eigen::Matrix<double, 3, 2> U = Eigen::Matrix<double, 3, 2>::Zero(), V = U;
  Eigen::Matrix2d Q = Eigen::Matrix2d::Zero();
  Eigen::Vector3d b_u = Eigen::Vector3d::Zero(), b_v = Eigen::Vector3d::Zero();
  Eigen::Vector2d b_q = Eigen::Vector2d::Zero();
  const double s = Ts(0, 0), t = Td(0, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = s * src[i].x() + Ts(0, 2), y = s * src[i].y() + Ts(1, 2);
    const double u = t * dst[i].x() + Td(0, 2), v = t * dst[i].y() + Td(1, 2);
    const Eigen::Vector3d p(x, y, 1.0);
    const Eigen::Matrix3d pp = p * p.transpose();
    M += pp;
    U += u * pp.leftCols<2>();
    V += v * pp.leftCols<2>();
    const double q = u * u + v * v;
    Q += q * pp.topLeftCorner<2, 2>();
    b_u += u * p;
    b_v += v * p;
    b_q -= q * p.head<2>();
  }
  // A (near-)zero Cholesky pivot of M or of the Schur complement S: the points do not
  // determine a homography. Both are small and, in normalised coordinates, well
  // conditioned: their inverses are written out (cofactors).
  const double m1 = M(0, 0), m2 = M(1, 1) - M(0, 1) * M(0, 1) / m1,
               m3 = M.determinant() / (m1 * m2);
  const Eigen::Matrix3d M_inv = M.inverse();
  const Eigen::Matrix<double, 3, 2> Mi_U = M_inv * U, Mi_V = M_inv * V;
  const Eigen::Vector3d Mi_bu = M_inv * b_u, Mi_bv = M_inv * b_v;
  const Eigen::Matrix2d S = Q - U.transpose() * Mi_U - V.transpose() * Mi_V;
  const Eigen::Vector2d r = b_q + U.transpose() * Mi_bu + V.transpose() * Mi_bv;
  const double pivots[5] = {m1, m2, m3, S(0, 0), S(1, 1) - S(0, 1) * S(0, 1) / S(0, 0)};
  const double largest = *std::max_element(pivots, pivots + 5);
  for (double pivot : pivots) {
    if (!(pivot > 1e-12 * largest)) return std::nullopt;
  }
  const Eigen::Vector2d h78 = S.inverse() * r;
  const Eigen::Vector3d h123 = Mi_bu + Mi_U * h78, h456 = Mi_bv + Mi_V * h78;
  Eigen::Matrix3d Hn;
  Hn << h123.transpose(), h456.transpose(), h78.x(), h78.y(), 1.0;
  // Td is a scaling by t and a shift: its inverse undoes them.
  Eigen::Matrix3d Td_inv;
  Td_inv << 1 / t, 0, -Td(0, 2) / t, 0, 1 / t, -Td(1, 2) / t, 0, 0, 1;
  Eigen::Matrix3d H = Td_inv * Hn * Ts;
  if (std::abs(H(2, 2)) < 1e-15) return std::nullopt;
  H /= H(2, 2);
  if (!H.allFinite()) return std::nullopt;
  return H;
}

bool DeterminesHomography(const std::vector<Eigen::Vector2d>& points) {
  const std::size_t n = points.size();
  if (n < 4) return false;
  const double scale = (points[0] - points[1]).norm() + 1e-12;
  // How many points lie on the line through points i and j (none if they coincide).
  const auto on_line = [&](std::size_t i, std::size_t j) -> std::size_t {
    const Eigen::Vector2d d = points[j] - points[i];
    const double length = d.norm();
    if (length < 1e-9 * scale) return 0;
    std::size_t count = 0;
    for (const auto& p : points) {
      const Eigen::Vector2d e = p - points[i];
      count += std::abs(d.x() * e.y() - d.y() * e.x()) <= 1e-6 * length * scale;
    }
    return count;
  };
  // A line through all but one point holds two of the first three: three lines to try,
  // unless two of those coincide (then every pair, as the definition reads).
  const double first_gap = std::min({(points[1] - points[0]).norm(), (points[2] - points[0]).norm(),
                                     (points[2] - points[1]).norm()});
  if (first_gap >= 1e-9 * scale) {
    return on_line(0, 1) + 1 < n && on_line(0, 2) + 1 < n && on_line(1, 2) + 1 < n;
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      if (on_line(i, j) + 1 >= n) return false;
    }
  }
  return true;
}

std::optional<Eigen::Matrix3d> FitAffine(const std::vector<Eigen::Vector2d>& src,
                                         const std::vector<Eigen::Vector2d>& dst) {
  if (dst.size() != src.size()) return std::nullopt;
  return FitAffine(src.data(), dst.data(), src.size());
}

std::optional<Eigen::Matrix3d> FitAffine(const Eigen::Vector2d* src, const Eigen::Vector2d* dst,
                                         std::size_t n) {
  if (n < 3) return std::nullopt;
  // Around the centroids the normal equations decouple: the translation takes the
  // centroid to the centroid, and the linear part A solves A C = D with the 2x2 scatter
  // C = sum s s' of the centred sources s and D = sum d s' of the centred images d.
  Eigen::Vector2d src_mean = Eigen::Vector2d::Zero(), dst_mean = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    src_mean += src[i];
    dst_mean += dst[i];
  }
  src_mean /= static_cast<double>(n);
  dst_mean /= static_cast<double>(n);
  Eigen::Matrix2d C = Eigen::Matrix2d::Zero(), D = Eigen::Matrix2d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d s = src[i] - src_mean;
    C += s * s.transpose();
    D += (dst[i] - dst_mean) * s.transpose();
  }
  // Collinear sources: a (near-)zero pivot of C against the larger of its diagonal.
  const double larger = std::max(C(0, 0), C(1, 1)), determinant = C.determinant();
  if (!(larger > 0.0) || !(determinant > 1e-12 * larger * larger)) return std::nullopt;
  const Eigen::Matrix2d A = D * C.inverse();
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  H.topLeftCorner<2, 2>() = A;
  H.topRightCorner<2, 1>() = dst_mean - A * src_mean;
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
