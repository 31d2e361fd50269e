// Map building: a simulated warehouse driven in a lawnmower pattern, rendered, detected,
// chained and optimised, against the ground truth in the reference landmark's frame.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "zenith/geometry/pose.hpp"
#include "zenith/map/map_builder.hpp"
#include "zenith/sim/renderer.hpp"
#include "zenith/sim/trajectory.hpp"

namespace zenith::map {
namespace {

struct Errors {
  double position_rms_m = 0, yaw_rms_rad = 0, height_rms_m = 0;
  int compared = 0;
};

// Truth expressed in the map's world frame: the reference landmark projected to the floor.
// With `align`, the built map is first moved by the rigid (x, y, yaw) motion that fits it
// best to the truth: that measures the map's shape, free of the gauge (the reference's own
// yaw is observed through its 15 cm of dots, so a fraction of a milliradian of it turns
// the whole map, and 30 m away that is centimetres).
Errors Compare(const LandmarkMap& truth, const LandmarkMap& built, bool align) {
  const MapLandmark& ref = *truth.Find(*built.reference_id);
  const double c = std::cos(-ref.yaw_rad), s = std::sin(-ref.yaw_rad);
  std::vector<Eigen::Vector2d> t_xy, b_xy;
  std::vector<double> yaw_error, height_error;
  for (const auto& l : built.landmarks) {
    const MapLandmark* t = truth.Find(l.id);
    if (!t) continue;
    const double dx = t->x_m - ref.x_m, dy = t->y_m - ref.y_m;
    t_xy.emplace_back(c * dx - s * dy, s * dx + c * dy);
    b_xy.emplace_back(l.x_m, l.y_m);
    yaw_error.push_back(WrapAngle(l.yaw_rad - (t->yaw_rad - ref.yaw_rad)));
    height_error.push_back(l.z_m - t->z_m);
  }
  Eigen::Matrix2d R = Eigen::Matrix2d::Identity();
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();
  double rotation = 0.0;
  if (align) {  // 2-D Kabsch
    Eigen::Vector2d mt = Eigen::Vector2d::Zero(), mb = Eigen::Vector2d::Zero();
    for (std::size_t i = 0; i < t_xy.size(); ++i) mt += t_xy[i], mb += b_xy[i];
    mt /= t_xy.size();
    mb /= b_xy.size();
    double sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < t_xy.size(); ++i) {
      const Eigen::Vector2d a = b_xy[i] - mb, b = t_xy[i] - mt;
      sxx += a.dot(b);
      sxy += a.x() * b.y() - a.y() * b.x();
    }
    rotation = std::atan2(sxy, sxx);
    R << std::cos(rotation), -std::sin(rotation), std::sin(rotation), std::cos(rotation);
    shift = mt - R * mb;
  }
  Errors e;
  for (std::size_t i = 0; i < t_xy.size(); ++i) {
    e.position_rms_m += (R * b_xy[i] + shift - t_xy[i]).squaredNorm();
    e.yaw_rms_rad += std::pow(WrapAngle(yaw_error[i] + rotation), 2);
    e.height_rms_m += height_error[i] * height_error[i];
    ++e.compared;
  }
  e.position_rms_m = std::sqrt(e.position_rms_m / e.compared);
  e.yaw_rms_rad = std::sqrt(e.yaw_rms_rad / e.compared);
  e.height_rms_m = std::sqrt(e.height_rms_m / e.compared);
  return e;
}

TEST(MapBuild, WarehouseLawnmowerOptimisedBeatsChained) {
  sim::GridSceneOptions o;
  o.size_x_m = 30;
  o.size_y_m = 10;
  o.spacing_m = 30.0 / 19;  // 20 x 5 = 100 landmarks
  o.spacing_y_m = 2.5;
  o.z_min_m = 2.8;
  o.z_max_m = 3.2;
  o.lamps = false;
  o.seed = 4;
  const sim::Scene scene = sim::MakeGridScene(o);
  ASSERT_EQ(scene.map.landmarks.size(), 100u);
  const CameraModel camera = MakeIdealCamera(640, 480, 400.0);
  RobotConfig robot;
  robot.T_base_camera.translation().z() = 0.3;
  sim::LawnmowerOptions path;
  path.x0_m = 0;
  path.x1_m = 30;
  path.y0_m = 0;
  path.y1_m = 10;
  path.lane_spacing_m = 1.25;
  path.frame_rate_hz = 10;
  path.speed_mps = 1.43;  // about 2000 frames over the area
  const auto poses = sim::LawnmowerTrajectory(path);
  ASSERT_GE(poses.size(), 1950u);
  detect::Detector detector;  // mapping mode: no map yet, every valid ID is reported
  std::vector<FrameObservation> frames;
  for (std::size_t i = 0; i < poses.size() && i < 2000; ++i) {
    sim::RenderOptions render;
    render.seed = 1 + i;
    const auto frame = sim::Render(
        scene, camera,
        MakeBasePose(poses[i].x_m, poses[i].y_m, poses[i].yaw_rad) * robot.T_base_camera, render);
    frames.push_back({static_cast<std::int64_t>(poses[i].time_s * 1e9), "frame" + std::to_string(i),
                      detector.Detect(frame.image).landmarks});
  }
  MapBuildOptions options;
  options.reference_id = scene.map.landmarks.front().id;
  const MapBuildResult r = BuildMap(frames, camera, robot, scene.map.landmark_types, options);
  const Errors chained = Compare(scene.map, r.chained, true),
               optimised = Compare(scene.map, r.optimized, true);
  const Errors absolute = Compare(scene.map, r.optimized, false);
  const auto print = [](const char* what, const Errors& e) {
    std::printf("%-28s position RMS %6.2f mm, yaw RMS %.4f deg, height RMS %.2f mm\n", what,
                e.position_rms_m * 1e3, e.yaw_rms_rad * 180 / M_PI, e.height_rms_m * 1e3);
  };
  std::printf("%s\n", r.summary.BriefReport().c_str());
  print("chained (shape):", chained);
  print("optimised (shape):", optimised);
  print("optimised (reference frame):", absolute);
  EXPECT_EQ(optimised.compared, 100);
  EXPECT_LE(optimised.position_rms_m, 0.003);
  EXPECT_LE(optimised.yaw_rms_rad, 0.1 * M_PI / 180);
  EXPECT_LT(optimised.position_rms_m, chained.position_rms_m);
  EXPECT_GT(r.summary.loop_closures, 0);
  // Every mapped landmark carries its quality.
  for (const auto& l : r.optimized.landmarks) {
    if (l.id == options.reference_id) continue;
    ASSERT_TRUE(l.std_xy_m.has_value()) << l.id;
    EXPECT_GT(*l.observations, 1);
  }
}

}  // namespace
}  // namespace zenith::map

namespace zenith::map {
namespace {

// Self-calibration: frames rendered through the true camera, mapped with a calibration
// 4 px off in the principal point and with radial distortion it does not have.
TEST(MapBuild, RefinesAWrongCalibration) {
  sim::GridSceneOptions o;
  o.size_x_m = 8;
  o.size_y_m = 5;
  o.spacing_m = 1.6;
  o.spacing_y_m = 1.25;
  o.z_min_m = 2.7;
  o.z_max_m = 3.1;
  o.lamps = false;
  const sim::Scene scene = sim::MakeGridScene(o);
  const CameraModel truth = MakeIdealCamera(640, 480, 400.0);
  RobotConfig robot;
  robot.T_base_camera.translation().z() = 0.3;
  sim::LawnmowerOptions path;
  path.x1_m = 8;
  path.y1_m = 5;
  path.lane_spacing_m = 0.6;
  path.speed_mps = 1.0;
  path.frame_rate_hz = 10;
  detect::Detector detector;
  std::vector<FrameObservation> frames;
  for (const auto& p : sim::LawnmowerTrajectory(path)) {
    sim::RenderOptions render;
    render.seed = frames.size() + 1;
    const auto frame = sim::Render(
        scene, truth, MakeBasePose(p.x_m, p.y_m, p.yaw_rad) * robot.T_base_camera, render);
    frames.push_back({0, "", detector.Detect(frame.image).landmarks});
  }
  CameraModel wrong = truth;
  wrong.cx_px += 4.0;
  wrong.cy_px -= 3.0;
  wrong.distortion[0] = 0.02;
  MapBuildOptions options;
  options.reference_id = scene.map.landmarks.front().id;
  options.compute_covariance = false;
  const MapBuildResult fixed = BuildMap(frames, wrong, robot, scene.map.landmark_types, options);
  options.refine_intrinsics = true;
  const MapBuildResult refined = BuildMap(frames, wrong, robot, scene.map.landmark_types, options);
  std::printf(
      "refined camera: fx %.2f fy %.2f cx %.2f cy %.2f (truth 400, 400, 319.5, 239.5); dot RMS "
      "%.3f px fixed, "
      "%.3f px refined\n",
      refined.camera.fx_px, refined.camera.fy_px, refined.camera.cx_px, refined.camera.cy_px,
      fixed.summary.final_rms_px, refined.summary.final_rms_px);
  EXPECT_EQ(refined.camera.fx_px, 400.0);  // not refined: unobservable from a ceiling
  EXPECT_NEAR(refined.camera.cx_px, 319.5, 0.5);
  EXPECT_NEAR(refined.camera.cy_px, 239.5, 0.5);
  EXPECT_NEAR(refined.camera.distortion[0], 0.0, 0.005);
  EXPECT_LT(refined.summary.final_rms_px, fixed.summary.final_rms_px);
  EXPECT_LT(Compare(scene.map, refined.optimized, true).position_rms_m,
            Compare(scene.map, fixed.optimized, true).position_rms_m);
}

}  // namespace
}  // namespace zenith::map
