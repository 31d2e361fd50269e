// Map building time (chaining, optimisation, covariance) for a warehouse of N landmarks
// driven over in N * 20 frames: 100 / 2000 and 4x that. Observations are the projected
// dots with 0.03 px noise (what the detector delivers), so the benchmark times the
// mapping, not the rendering.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "support/ordered_draws.hpp"
#include "zenith/map/map_builder.hpp"
#include "zenith/sim/scene.hpp"
#include "zenith/sim/trajectory.hpp"

namespace {

using namespace zenith;

struct Warehouse {
  sim::Scene scene;
  std::vector<map::FrameObservation> frames;
  CameraModel camera = MakeIdealCamera(640, 480, 400.0);
  RobotConfig robot;
};

Warehouse MakeWarehouse(int scale) {  // scale 1: 30 m x 10 m, 100 landmarks, 2000 frames
  Warehouse w;
  w.robot.T_base_camera.translation().z() = 0.3;
  sim::GridSceneOptions o;
  o.size_x_m = 30.0 * scale;
  o.size_y_m = 10.0;
  o.spacing_m = 30.0 / 19;
  o.spacing_y_m = 2.5;
  o.z_min_m = 2.8;
  o.z_max_m = 3.2;
  o.lamps = false;
  w.scene = sim::MakeGridScene(o);
  sim::LawnmowerOptions path;
  path.x1_m = o.size_x_m;
  path.y1_m = 10.0;
  path.lane_spacing_m = 1.25;
  path.frame_rate_hz = 10;
  path.speed_mps = 1.43;
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 0.03);
  const LandmarkType type;
  for (const auto& pose : sim::LawnmowerTrajectory(path)) {
    const Eigen::Isometry3d T_camera_world =
        (MakeBasePose(pose.x_m, pose.y_m, pose.yaw_rad) * w.robot.T_base_camera).inverse();
    map::FrameObservation f;
    for (const auto& l : w.scene.map.landmarks) {
      const Eigen::Isometry3d T_camera_landmark = T_camera_world * l.T_world_landmark();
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
        d.dots.push_back({k, px + test::DrawVector2(noise, rng)});
      }
      d.pitch_px = 400.0 * 0.05 / T_camera_landmark.translation().z();
      f.landmarks.push_back(d);
    }
    w.frames.push_back(std::move(f));
  }
  return w;
}

void ZenithMapBuild(benchmark::State& state) {
  const Warehouse w = MakeWarehouse(static_cast<int>(state.range(0)));
  map::MapBuildOptions options;
  options.reference_id = w.scene.map.landmarks.front().id;
  map::MapBuildSummary summary;
  for (auto _ : state) {
    summary =
        map::BuildMap(w.frames, w.camera, w.robot, w.scene.map.landmark_types, options).summary;
  }
  state.counters["landmarks"] = summary.landmarks;
  state.counters["frames"] = summary.frames;
  state.counters["rms_px"] = summary.final_rms_px;
  state.counters["chain_s"] = summary.chaining_seconds;
  state.counters["optimise_s"] = summary.optimisation_seconds;
  state.counters["cov_s"] = summary.covariance_seconds;
}
BENCHMARK(ZenithMapBuild)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
