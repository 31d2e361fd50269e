// Plane-to-plane fits: exact recovery, the least-squares solutions under noise (checked
// against plain solves written here: the DLT's 8x8 normal equations, the affine map's
// QR), and degenerate point sets.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <random>
#include <vector>

#include "support/ordered_draws.hpp"
#include "zenith/geometry/homography.hpp"

namespace zenith {
namespace {

// A grid-to-image homography like a landmark's or a calibration board's: scale, rotation,
// offset and a little perspective.
Eigen::Matrix3d RandomHomography(std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const double scale = 8.0 + 40.0 * (unit(rng) + 1.0), angle = M_PI * unit(rng);
  Eigen::Matrix3d H;
  H << scale * std::cos(angle), -scale * std::sin(angle), 320 + 200 * unit(rng),
      scale * std::sin(angle), scale * std::cos(angle), 240 + 150 * unit(rng), 0.02 * unit(rng),
      0.02 * unit(rng), 1.0;
  return H;
}

std::vector<Eigen::Vector2d> GridPoints(int side) {
  std::vector<Eigen::Vector2d> grid;
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x) grid.emplace_back(x, y);
  return grid;
}

// The inhomogeneous DLT (h33 = 1) in Hartley-normalised coordinates, solved through the
// full 8x8 normal equations: the definition FitHomography must meet.
Eigen::Matrix3d ReferenceFit(const std::vector<Eigen::Vector2d>& src,
                             const std::vector<Eigen::Vector2d>& dst) {
  const auto normalising = [](const std::vector<Eigen::Vector2d>& points) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& p : points) mean += p;
    mean /= static_cast<double>(points.size());
    double spread = 0.0;
    for (const auto& p : points) spread += (p - mean).norm();
    const double s = std::sqrt(2.0) * static_cast<double>(points.size()) / spread;
    Eigen::Matrix3d T;
    T << s, 0, -s * mean.x(), 0, s, -s * mean.y(), 0, 0, 1;
    return T;
  };
  const Eigen::Matrix3d Ts = normalising(src), Td = normalising(dst);
  Eigen::MatrixXd A(2 * src.size(), 8);
  Eigen::VectorXd b(2 * src.size());
  for (std::size_t i = 0; i < src.size(); ++i) {
    const Eigen::Vector3d p = Ts * src[i].homogeneous(), q = Td * dst[i].homogeneous();
    const double x = p.x(), y = p.y(), u = q.x(), v = q.y();
    A.row(2 * i) << x, y, 1, 0, 0, 0, -u * x, -u * y;
    A.row(2 * i + 1) << 0, 0, 0, x, y, 1, -v * x, -v * y;
    b(2 * i) = u;
    b(2 * i + 1) = v;
  }
  const Eigen::VectorXd h = (A.transpose() * A).ldlt().solve(A.transpose() * b);
  Eigen::Matrix3d Hn;
  Hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), 1.0;
  Eigen::Matrix3d H = Td.inverse() * Hn * Ts;
  return H / H(2, 2);
}

TEST(FitHomography, RecoversExactHomographies) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Matrix3d truth = RandomHomography(rng);
    const auto src = GridPoints(trial % 2 ? 4 : 2);
    std::vector<Eigen::Vector2d> dst;
    for (const auto& p : src) dst.push_back(ApplyHomography(truth, p));
    const auto H = FitHomography(src, dst);
    ASSERT_TRUE(H) << "trial " << trial;
    EXPECT_LT((*H - truth).norm() / truth.norm(), 1e-10) << "trial " << trial;
  }
}

TEST(FitHomography, NoisyPointsGiveTheLeastSquaresSolutionOfTheNormalEquations) {
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.5);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Matrix3d truth = RandomHomography(rng);
    const auto src = GridPoints(4 + trial % 5);
    std::vector<Eigen::Vector2d> dst;
    for (const auto& p : src)
      dst.push_back(ApplyHomography(truth, p) + test::DrawVector2(noise, rng));
    const auto H = FitHomography(src, dst);
    ASSERT_TRUE(H) << "trial " << trial;
    const Eigen::Matrix3d expected = ReferenceFit(src, dst);
    EXPECT_LT((*H - expected).norm() / expected.norm(), 1e-9) << "trial " << trial;
    // And close to the truth: within a pixel over the grid.
    for (const auto& p : src)
      EXPECT_LT((ApplyHomography(*H, p) - ApplyHomography(truth, p)).norm(), 1.5);
  }
}

TEST(FitHomography, DegeneratePointsGiveNoHomography) {
  const std::vector<Eigen::Vector2d> three = {{0, 0}, {1, 0}, {0, 1}};
  EXPECT_FALSE(FitHomography(three, three));
  const std::vector<Eigen::Vector2d> collinear = {{0, 0}, {1, 0}, {2, 0}, {3, 0}, {5, 0}};
  EXPECT_FALSE(FitHomography(collinear, collinear));
  const std::vector<Eigen::Vector2d> coincident(6, Eigen::Vector2d(2, 3));
  EXPECT_FALSE(FitHomography(coincident, coincident));
  // All but one on a line: no homography is determined, and the affine fit is used.
  const std::vector<Eigen::Vector2d> line_and_one = {{0, 0}, {1, 0}, {2, 0}, {3, 0}, {1, 1}};
  EXPECT_FALSE(DeterminesHomography(line_and_one));
  std::vector<Eigen::Vector2d> shifted;
  for (const auto& p : line_and_one) shifted.push_back(2.0 * p + Eigen::Vector2d(5, 7));
  const auto H = FitProjectiveOrAffine(line_and_one, shifted);
  ASSERT_TRUE(H);
  for (std::size_t i = 0; i < shifted.size(); ++i)
    EXPECT_LT((ApplyHomography(*H, line_and_one[i]) - shifted[i]).norm(), 1e-9);
  const std::vector<Eigen::Vector2d> mismatched = {{0, 0}, {1, 0}, {0, 1}, {1, 1}};
  EXPECT_FALSE(FitHomography(mismatched, three));
}

// The definition, pair by pair: no line through all but one of the points.
bool NoLineThroughAllButOne(const std::vector<Eigen::Vector2d>& points) {
  if (points.size() < 4) return false;
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (std::size_t j = i + 1; j < points.size(); ++j) {
      const Eigen::Vector2d d = points[j] - points[i];
      if (d.norm() == 0) continue;
      std::size_t on_line = 0;
      for (const auto& p : points) {
        const Eigen::Vector2d e = p - points[i];
        on_line += d.x() * e.y() - d.y() * e.x() == 0;
      }
      if (on_line + 1 >= points.size()) return false;
    }
  }
  return true;
}

// Every subset of a landmark's cells that a detection can hold, in random orders, with
// repeated points now and then: as the definition.
TEST(DeterminesHomography, AgreesWithTheDefinitionOnGridSubsets) {
  std::mt19937 rng(17);
  int determined = 0, not_determined = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    std::vector<Eigen::Vector2d> points;
    for (int k = 0; k < 16; ++k) {
      if (rng() % 3 == 0) points.emplace_back(k % 4, k / 4);
    }
    if (trial % 7 == 0 && !points.empty()) points.push_back(points[rng() % points.size()]);
    std::shuffle(points.begin(), points.end(), rng);
    const bool expected = NoLineThroughAllButOne(points);
    EXPECT_EQ(DeterminesHomography(points), expected) << "trial " << trial;
    (expected ? determined : not_determined) += 1;
  }
  EXPECT_GT(determined, 500);
  EXPECT_GT(not_determined, 500);
}

TEST(FitAffine, NoisyPointsGiveTheLeastSquaresAffineMap) {
  std::mt19937 rng(13);
  std::normal_distribution<double> noise(0.0, 0.5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Matrix3d truth = RandomHomography(rng);
    truth.row(2) << 0, 0, 1;
    std::vector<Eigen::Vector2d> src, dst;
    for (int i = 0; i < 3 + trial % 14; ++i) {
      src.push_back(4 * test::DrawVector2(unit, rng));
      dst.push_back(ApplyHomography(truth, src.back()) + test::DrawVector2(noise, rng));
    }
    // Least squares over the rows (x, y, 1), one column of unknowns per image axis.
    Eigen::MatrixXd A(src.size(), 3), B(src.size(), 2);
    for (std::size_t i = 0; i < src.size(); ++i) {
      A.row(i) << src[i].x(), src[i].y(), 1.0;
      B.row(i) = dst[i].transpose();
    }
    const Eigen::MatrixXd X = A.colPivHouseholderQr().solve(B);
    const auto H = FitAffine(src, dst);
    ASSERT_TRUE(H) << "trial " << trial;
    EXPECT_LT((H->topRows<2>() - X.transpose()).norm() / X.norm(), 1e-9) << "trial " << trial;
    EXPECT_EQ(H->row(2), Eigen::RowVector3d(0, 0, 1));
  }
}

TEST(FitAffine, CollinearOrTooFewPointsGiveNoMap) {
  const std::vector<Eigen::Vector2d> two = {{0, 0}, {1, 0}};
  EXPECT_FALSE(FitAffine(two, two));
  const std::vector<Eigen::Vector2d> collinear = {{0, 0}, {1, 1}, {2, 2}, {5, 5}};
  EXPECT_FALSE(FitAffine(collinear, collinear));
  const std::vector<Eigen::Vector2d> coincident(4, Eigen::Vector2d(1, 2));
  EXPECT_FALSE(FitAffine(coincident, coincident));
  const std::vector<Eigen::Vector2d> three = {{0, 0}, {1, 0}, {0, 1}};
  EXPECT_FALSE(FitAffine(three, two));
  ASSERT_TRUE(FitAffine(three, three));
  EXPECT_LT((*FitAffine(three, three) - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

}  // namespace
}  // namespace zenith
