#include "support/warehouse.hpp"

#include <cmath>
#include <random>

#include "support/ordered_draws.hpp"
#include "zenith/sim/trajectory.hpp"

namespace zenith::test {

Warehouse MakeWarehouse(int scale) {
  constexpr double kSpacing_m = 2.5;
  constexpr int kFramesPerLandmark = 20;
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

  // A dense path, then as many poses as the frames wanted, evenly along it.
  sim::LawnmowerOptions path;
  path.x1_m = o.size_x_m;
  path.y1_m = o.size_y_m;
  path.lane_spacing_m = kSpacing_m / 2;
  path.speed_mps = 0.5;
  path.frame_rate_hz = 10;
  const std::vector<sim::TrajectoryPose> dense = sim::LawnmowerTrajectory(path);
  const std::size_t wanted = kFramesPerLandmark * w.scene.map.landmarks.size();

  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 0.03);
  const LandmarkType type;
  for (std::size_t i = 0; i < wanted; ++i) {
    const auto& pose = dense[i * (dense.size() - 1) / std::max<std::size_t>(1, wanted - 1)];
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

}  // namespace zenith::test
