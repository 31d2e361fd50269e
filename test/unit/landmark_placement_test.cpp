// Relative-pose averaging (core/map/landmark_placement): a map drifted the way chaining
// drifts (turned and stretched more the farther from the reference, with yaw errors) is
// put back from the frames' relative poses alone.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "../../core/map/landmark_placement.hpp"
#include "support/warehouse.hpp"
#include "zenith/geometry/pose.hpp"

namespace zenith::map {
namespace {

TEST(RelativePoseAveraging, PutsADriftedMapBackFromTheFramesAlone) {
  const test::Warehouse w = test::MakeWarehouse(1);
  const LandmarkMap truth = test::TruthInReferenceFrame(w.scene.map);
  LandmarkMap drifted = truth;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (std::size_t k = 1; k < drifted.landmarks.size(); ++k) {
    MapLandmark& l = drifted.landmarks[k];
    const double r = std::hypot(l.x_m, l.y_m);
    const Eigen::Vector2d p =
        1.01 * (Eigen::Rotation2Dd(0.02) * Eigen::Vector2d(l.x_m, l.y_m));  // 2 %, 20 mrad
    l.x_m = p.x() + 0.002 * r * noise(rng);
    l.y_m = p.y() + 0.002 * r * noise(rng);
    l.z_m += 0.05 * noise(rng);
    l.yaw_rad = WrapAngle(l.yaw_rad + 0.05 * noise(rng));
  }
  MapLandmark lonely;  // seen by no frame: stays where it is
  lonely.id = 4094;
  lonely.x_m = 500.0;
  drifted.landmarks.push_back(lonely);
  const double before_m = test::CompareWithTruth(w.scene.map, drifted).shape_rms_m;

  const AveragingSummary summary = AverageRelativePoses(w.frames, {CameraRig{w.camera, w.robot}},
                                                        {truth.landmarks.front().id}, &drifted);
  const double after_m = test::CompareWithTruth(w.scene.map, drifted).shape_rms_m;
  double yaw_sq = 0, z_sq = 0;
  for (std::size_t k = 0; k < truth.landmarks.size(); ++k) {
    yaw_sq += std::pow(WrapAngle(drifted.landmarks[k].yaw_rad - truth.landmarks[k].yaw_rad), 2);
    z_sq += std::pow(drifted.landmarks[k].z_m - truth.landmarks[k].z_m, 2);
  }
  const double yaw_rms = std::sqrt(yaw_sq / truth.landmarks.size());
  const double z_rms = std::sqrt(z_sq / truth.landmarks.size());
  std::cout << "averaging: " << summary.pairs << " pairs, " << summary.corrected
            << " landmarks placed; shape RMS " << 1e3 * before_m << " -> " << 1e3 * after_m
            << " mm, yaw RMS " << yaw_rms * 180 / M_PI << " deg, height RMS " << 1e3 * z_rms
            << " mm\n";
  EXPECT_EQ(summary.corrected, static_cast<int>(truth.landmarks.size()) - 1);
  EXPECT_GT(before_m, 0.1);
  // An initial guess, not the optimum (0.4 mm here): 2.5 mm measured, from 194 mm.
  EXPECT_LT(after_m, 0.005);
  EXPECT_LT(yaw_rms, 0.2 * M_PI / 180);
  EXPECT_LT(z_rms, 0.01);
  EXPECT_EQ(drifted.landmarks.back().x_m, 500.0);
}

}  // namespace
}  // namespace zenith::map
