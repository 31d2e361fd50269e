// Pose from detections (no image work): the joint estimate for 1 and 10 landmarks.
#include <benchmark/benchmark.h>

#include "zenith/detect/detector.hpp"
#include "zenith/geometry/robot_config.hpp"
#include "zenith/localize/localizer.hpp"
#include "zenith/sim/renderer.hpp"

namespace {

using namespace zenith;

void ZenithLocate(benchmark::State& state) {
  sim::GridSceneOptions o;
  o.size_x_m = 2.0;
  o.size_y_m = 1.0;
  o.spacing_m = 0.45;  // 15 landmarks, up to 10 or more in view
  o.z_min_m = o.z_max_m = 2.8;
  o.lamps = false;
  const sim::Scene scene = sim::MakeGridScene(o);
  const CameraModel camera = MakeIdealCamera(640, 480, 400.0);
  RobotConfig robot;
  robot.T_base_camera.translation().z() = 0.3;
  Eigen::Isometry3d T_world_camera = MakeBasePose(0.9, 0.45, 0.2) * robot.T_base_camera;
  const auto frame = sim::Render(scene, camera, T_world_camera, {});
  detect::Detector detector;
  detector.SetMap(scene.map);
  auto detections = detector.Detect(frame.image).landmarks;
  detections.resize(
      std::min<std::size_t>(detections.size(), static_cast<std::size_t>(state.range(0))));
  const localize::Localizer localizer(scene.map, camera, robot);
  for (auto _ : state) benchmark::DoNotOptimize(localizer.Locate(detections, 0));
  state.counters["landmarks"] = static_cast<double>(detections.size());
}
BENCHMARK(ZenithLocate)->Arg(1)->Arg(10)->Unit(benchmark::kMicrosecond);

}  // namespace
