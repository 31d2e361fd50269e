#include "support/warehouse.hpp"

#include <cmath>
#include <random>

#include "support/ordered_draws.hpp"
#include "zenith/geometry/pose.hpp"
#include "zenith/sim/trajectory.hpp"

namespace zenith::test {

Warehouse MakeWarehouse(int scale, int frames_per_landmark, std::uint64_t seed) {
  constexpr double kSpacing_m = 2.5;
  Warehouse w;
  w.robot.T_base_camera.translation().z() = 0.3;
  const int per_side = static_cast<int>(std::lround(10 * std::sqrt(static_cast<double>(scale))));
  sim::GridSceneOptions o;
  o.size_x_m = o.size_y_m = kSpacing_m * (per_side - 1);
  o.spacing_m = kSpacing_m;
  o.z_min_m = 2.8;
  o.z_max_m = 3.2;
  o.lamps = false;
  w.scene = sim::MakeGridScene(o);

  // The lanes, sampled at the spacing that gives as many poses as the frames wanted.
  sim::LawnmowerOptions path;
  path.x1_m = o.size_x_m;
  path.y1_m = o.size_y_m;
  path.lane_spacing_m = kSpacing_m / 2;
  const std::size_t wanted = frames_per_landmark * w.scene.map.landmarks.size();
  const int lanes = static_cast<int>(std::floor(path.y1_m / path.lane_spacing_m)) + 1;
  const double length_m = lanes * path.x1_m + (lanes - 1) * M_PI * path.lane_spacing_m / 2;
  path.frame_rate_hz = 10;
  path.speed_mps =
      length_m / static_cast<double>(std::max<std::size_t>(1, wanted)) * path.frame_rate_hz;
  const std::vector<sim::TrajectoryPose> poses = sim::LawnmowerTrajectory(path);

  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.03);
  const LandmarkType type;
  for (std::size_t i = 0; i < wanted; ++i) {
    const auto& pose = poses[i * (poses.size() - 1) / std::max<std::size_t>(1, wanted - 1)];
    const Eigen::Isometry3d T_camera_world =
        (MakeBasePose(pose.x_m, pose.y_m, pose.yaw_rad) * w.robot.T_base_camera).inverse();
    map::FrameObservation f;
    f.time_ns = static_cast<std::int64_t>(i) * 100'000'000;
    for (const auto& l : w.scene.map.landmarks) {
      const Eigen::Isometry3d T_camera_landmark = T_camera_world * l.T_world_landmark();
      if (T_camera_landmark.translation().z() <= 0) continue;
      const auto centre = w.camera.Project(T_camera_landmark.translation());
      if (!centre || centre->x() < 20 || centre->y() < 20 || centre->x() > 620 || centre->y() > 460)
        continue;
      detect::Detection d;
      d.id = l.id;
      d.type = "default";
      d.center_px = *centre;
      const std::uint16_t pattern = EncodePattern(l.id, false);
      for (int k = 0; k < kCellCount; ++k) {
        if (!(pattern & (1u << k))) continue;
        const Eigen::Vector2d px =
            *w.camera.Project(T_camera_landmark * type.CellCenter_L(CellOfBit(k)));
        d.dots.push_back({k, px + DrawVector2(noise, rng)});
      }
      d.pitch_px = w.camera.fx_px * type.pitch_m / T_camera_landmark.translation().z();
      f.landmarks.push_back(d);
    }
    w.frames.push_back(std::move(f));
  }
  return w;
}

LandmarkMap TruthInReferenceFrame(const LandmarkMap& truth) {
  LandmarkMap out = truth;
  const MapLandmark ref =
      truth.Find(*truth.reference_id) ? *truth.Find(*truth.reference_id) : truth.landmarks.front();
  const Eigen::Rotation2Dd R_ref_world(-ref.yaw_rad);
  for (auto& l : out.landmarks) {
    const Eigen::Vector2d p = R_ref_world * Eigen::Vector2d(l.x_m - ref.x_m, l.y_m - ref.y_m);
    l.x_m = p.x(), l.y_m = p.y(), l.yaw_rad = WrapAngle(l.yaw_rad - ref.yaw_rad);
  }
  return out;
}

MapError CompareWithTruth(const LandmarkMap& truth, const LandmarkMap& built) {
  const LandmarkMap expected = TruthInReferenceFrame(truth);
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> pairs;  // (truth, built)
  MapError e;
  double xy2 = 0, z2 = 0, yaw2 = 0;
  for (const auto& t : expected.landmarks) {
    const MapLandmark* b = built.Find(t.id);
    if (!b || t.id == *expected.reference_id) continue;
    pairs.emplace_back(Eigen::Vector2d(t.x_m, t.y_m), Eigen::Vector2d(b->x_m, b->y_m));
    const double d = (pairs.back().first - pairs.back().second).norm();
    xy2 += d * d, e.xy_max_m = std::max(e.xy_max_m, d);
    z2 += std::pow(b->z_m - t.z_m, 2);
    yaw2 += std::pow(WrapAngle(b->yaw_rad - t.yaw_rad), 2);
    if (b->std_xy_m && *b->std_xy_m > 0) {
      ++e.with_std;
      e.nees += d * d / (*b->std_xy_m * *b->std_xy_m);
      e.within_2std += d < 2 * *b->std_xy_m;
    }
  }
  if (e.with_std > 0) e.nees /= e.with_std, e.within_2std /= e.with_std;
  e.compared = static_cast<int>(pairs.size());
  if (pairs.empty()) return e;
  e.xy_rms_m = std::sqrt(xy2 / e.compared);
  e.z_rms_m = std::sqrt(z2 / e.compared);
  e.yaw_rms_rad = std::sqrt(yaw2 / e.compared);
  // The best rigid motion (2-D Procrustes): turn about the centroids, then shift.
  Eigen::Vector2d t_mean = Eigen::Vector2d::Zero(), b_mean = Eigen::Vector2d::Zero();
  for (const auto& [t, b] : pairs) t_mean += t, b_mean += b;
  t_mean /= e.compared, b_mean /= e.compared;
  double cross = 0, dot = 0;
  for (const auto& [t, b] : pairs) {
    const Eigen::Vector2d tc = t - t_mean, bc = b - b_mean;
    cross += tc.x() * bc.y() - tc.y() * bc.x(), dot += tc.dot(bc);
  }
  e.turn_rad = std::atan2(cross, dot);
  const Eigen::Rotation2Dd turn(e.turn_rad);
  const Eigen::Vector2d shift = b_mean - turn * t_mean;
  e.shift_m = shift.norm();
  double shape2 = 0;
  for (const auto& [t, b] : pairs) {
    const double d = (turn * t + shift - b).norm();
    shape2 += d * d, e.shape_max_m = std::max(e.shape_max_m, d);
  }
  e.shape_rms_m = std::sqrt(shape2 / e.compared);
  return e;
}

}  // namespace zenith::test
