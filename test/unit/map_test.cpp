// Map building: a simulated warehouse driven in a lawnmower pattern, rendered, detected,
// chained and optimised, against the ground truth in the reference landmark's frame.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "support/warehouse.hpp"
#include "zenith/detect/detector.hpp"
#include "zenith/geometry/pose.hpp"
#include "zenith/io/error.hpp"
#include "zenith/map/map_builder.hpp"
#include "zenith/map/observation_gate.hpp"
#include "zenith/sim/renderer.hpp"
#include "zenith/sim/trajectory.hpp"

namespace zenith::map {
namespace {

// Tolerances, each from what it bounds. At 2.5 m and f = 400 px one pixel is 6.25 mm; the
// map optimiser's dot residual is about 0.05 px (kDotSigma_px in map_builder.cpp), 0.3 mm
// per dot, averaged over hundreds of dots per landmark.
// A 100-landmark warehouse: 3 mm RMS holds the worst-connected corner of the chain; the
// yaw of a 0.15 m landmark to 0.1 degree is 0.26 mm at its edge, the same order.
constexpr double kMapPosition_m = 0.003, kMapYaw_rad = 0.1 * M_PI / 180;
// Heights are observed only through the landmarks' apparent size (pitch): 1 cm.
constexpr double kMapHeight_m = 0.01;
// Intrinsics refined from a ceiling: the principal point to half a pixel, k1 to 0.005
// (at the image corner, r^2 ~ 0.4: 0.8 px).
constexpr double kPrincipalPoint_px = 0.5, kRefinedK1 = 0.005;
// A landmark moved 30 px (19 cm at 2.5 m) in replayed frames: gated, the map keeps it
// within the warehouse tolerance's order; ungated, it moves by a good part of the 19 cm.
constexpr double kGatedMove_m = 0.005, kUngatedMoveAtLeast_m = 0.05;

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
  EXPECT_LE(optimised.position_rms_m, kMapPosition_m);
  EXPECT_LE(optimised.yaw_rms_rad, kMapYaw_rad);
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
      refined.cameras[0].fx_px, refined.cameras[0].fy_px, refined.cameras[0].cx_px,
      refined.cameras[0].cy_px, fixed.summary.final_rms_px, refined.summary.final_rms_px);
  EXPECT_EQ(refined.cameras[0].fx_px, 400.0);  // not refined: unobservable from a ceiling
  EXPECT_NEAR(refined.cameras[0].cx_px, 319.5, kPrincipalPoint_px);
  EXPECT_NEAR(refined.cameras[0].cy_px, 239.5, kPrincipalPoint_px);
  EXPECT_NEAR(refined.cameras[0].distortion[0], 0.0, kRefinedK1);
  EXPECT_LT(refined.summary.final_rms_px, fixed.summary.final_rms_px);
  EXPECT_LT(Compare(scene.map, refined.optimized, true).position_rms_m,
            Compare(scene.map, fixed.optimized, true).position_rms_m);
}

}  // namespace
}  // namespace zenith::map

namespace zenith::map {
namespace {

// The detection issue's phantom landmarks: a 240-frame sequence under a ceiling whose IDs
// are drawn at random (not Hamming-separated, as many installations are), with lamps,
// sunlight, specks and the wide-angle lens's dim corners, mapped without a map. A missed
// dot reads as another valid ID; such misreads must not become landmarks.
struct PhantomRun {
  sim::Scene scene;
  MapBuildResult result;
  std::map<int, int> true_frames;  // frames in which each real landmark was decoded right
};

PhantomRun BuildRandomIdSequence(const MapBuildOptions& base) {
  PhantomRun run;
  sim::GridSceneOptions o;
  o.size_x_m = 8;
  o.size_y_m = 5;
  o.spacing_m = 1.0;
  o.z_min_m = 2.7;
  o.z_max_m = 2.9;
  o.lamps = true;
  o.seed = 11;
  run.scene = sim::MakeGridScene(o);
  std::mt19937_64 rng(5);
  std::vector<int> ids = AllValidIds();
  std::shuffle(ids.begin(), ids.end(), rng);
  for (std::size_t i = 0; i < run.scene.map.landmarks.size(); ++i)
    run.scene.map.landmarks[i].id = ids[i];
  run.scene.map.reference_id = run.scene.map.landmarks.front().id;
  CameraModel camera = MakeIdealCamera(640, 480, 410.0);
  camera.distortion = {-0.28, 0.09, 0, 0, 0, 0, 0, 0};
  RobotConfig robot;
  robot.T_base_camera.translation().z() = 0.3;
  sim::LawnmowerOptions path;
  path.x1_m = 8;
  path.y1_m = 5;
  path.lane_spacing_m = 1.0;
  path.speed_mps = 1.0;
  path.frame_rate_hz = 4.5;
  const auto poses = sim::LawnmowerTrajectory(path);
  detect::Detector detector;
  detector.SetCamera(camera);
  std::vector<FrameObservation> frames;
  for (std::size_t i = 0; i < poses.size() && i < 240; ++i) {
    sim::RenderOptions render;
    render.seed = 100 + i;
    render.sun_patches = static_cast<int>(i % 2);
    render.specks = 30;
    render.glows = static_cast<int>(i % 3 == 0);
    const auto frame = sim::Render(
        run.scene, camera,
        MakeBasePose(poses[i].x_m, poses[i].y_m, poses[i].yaw_rad) * robot.T_base_camera, render);
    FrameObservation f{static_cast<std::int64_t>(i), "frame" + std::to_string(i),
                       detector.Detect(frame.image).landmarks};
    for (const auto& d : f.landmarks) {
      for (const auto& t : frame.landmarks)
        if (t.id == d.id && (t.center_px - d.center_px).norm() < t.pitch_px)
          ++run.true_frames[d.id];
    }
    frames.push_back(std::move(f));
  }
  EXPECT_GE(frames.size(), 200u);
  MapBuildOptions options = base;
  options.reference_id = *run.scene.map.reference_id;
  options.compute_covariance = false;
  run.result = BuildMap(frames, camera, robot, run.scene.map.landmark_types, options);
  return run;
}

TEST(MapBuild, RandomIdsGiveNoPhantomLandmarks) {
  const PhantomRun run = BuildRandomIdSequence({});
  int phantoms = 0, missing = 0, eligible = 0;
  for (const auto& l : run.result.optimized.landmarks) {
    if (!run.scene.map.Find(l.id)) {
      ++phantoms;
      std::printf("  phantom %d at (%.3f, %.3f, %.3f), seen %d\n", l.id, l.x_m, l.y_m, l.z_m,
                  l.observations.value_or(0));
    }
  }
  for (const auto& [id, count] : run.true_frames) {
    if (count < 3) continue;
    ++eligible;
    if (!run.result.optimized.Find(id)) {
      ++missing;
      std::printf("  missing %d (decoded in %d frames)\n", id, count);
    }
  }
  std::printf("%s\nphantoms %d; real landmarks decoded in >= 3 frames: %d, mapped all but %d\n",
              run.result.summary.BriefReport().c_str(), phantoms, eligible, missing);
  EXPECT_EQ(phantoms, 0);
  EXPECT_EQ(missing, 0);
  EXPECT_GE(eligible, 30);
}

}  // namespace
}  // namespace zenith::map

namespace zenith::map {
namespace {

// The vetting rules on hand-made maps: each rule, its winner and its report.
LandmarkMap VettingMap() {
  LandmarkMap m;
  const auto add = [&m](int id, double x, double y, double z, int seen) {
    MapLandmark l;
    l.id = id;
    l.x_m = x;
    l.y_m = y;
    l.z_m = z;
    l.observations = seen;
    m.landmarks.push_back(l);
  };
  add(530, 0.0, 0.0, 2.8, 40);  // the reference
  add(1094, 1.5, 0.0, 2.8, 30);
  add(1094 ^ 64, 1.505, 0.008, 2.8, 2);  // one bit from 1094, 9 mm away: a misread
  add(2310, 3.0, 0.0, 2.8, 25);
  add(2312, 3.0, 1.5, 2.8, 25);  // not one bit from 2310 (two), and 1.5 m away
  add(4386, 0.0, 1.5, 5.6, 12);  // twice the ceiling height
  add(4390, 1.5, 1.5, 2.8, 2);   // seen twice
  add(2404, 4.5, 0.0, 2.8, 9);
  add(2406, 4.5, 0.12, 2.8, 9);  // overlapping footprints, seen as often: a tie
  m.reference_id = 530;
  return m;
}

TEST(MapVetting, EachRuleFindsItsLandmarkAndKeepsTheBetterOne) {
  const auto findings = VetLandmarks(VettingMap(), {530}, VettingOptions{});
  for (const auto& f : findings)
    std::printf("  %d %s %s%s\n", f.id, ToString(f.rule), f.reason.c_str(),
                f.excluded ? " (left out)" : "");
  const std::set<int> excluded = ExcludedIds(findings);
  EXPECT_EQ(excluded, (std::set<int>{1094 ^ 64, 4386, 4390, 2404, 2406}));
  const auto find = [&](int id, VettingRule rule) {
    for (const auto& f : findings)
      if (f.id == id && f.rule == rule) return &f;
    return static_cast<const VettingFinding*>(nullptr);
  };
  ASSERT_NE(find(1094 ^ 64, VettingRule::kAmbiguous), nullptr);
  EXPECT_EQ(find(1094 ^ 64, VettingRule::kAmbiguous)->other_id, 1094);
  ASSERT_NE(find(1094, VettingRule::kAmbiguous), nullptr);
  EXPECT_FALSE(find(1094, VettingRule::kAmbiguous)->excluded);  // the one seen more stays
  EXPECT_NE(find(4386, VettingRule::kHeightOutlier), nullptr);
  EXPECT_NE(find(4390, VettingRule::kFewObservations), nullptr);
  EXPECT_EQ(find(2310, VettingRule::kAmbiguous), nullptr);

  // Asked to, height outliers are reported and kept; fewer frames needed, the twice-seen
  // one stays; established landmarks are never left out.
  VettingOptions lenient;
  lenient.keep_height_outliers = true;
  lenient.min_observations = 2;
  const std::set<int> kept = ExcludedIds(VetLandmarks(VettingMap(), {530, 2404}, lenient));
  EXPECT_EQ(kept, (std::set<int>{1094 ^ 64, 2406}));
}

TEST(MapVetting, InstalledIdsDropEveryOtherDetectionBeforeMapping) {
  MapBuildOptions options;
  const PhantomRun unrestricted = BuildRandomIdSequence([] {
    MapBuildOptions o;
    o.vet = false;
    return o;
  }());
  options.vet = false;
  for (const auto& l : unrestricted.scene.map.landmarks) options.installed_ids.insert(l.id);
  const PhantomRun restricted = BuildRandomIdSequence(options);
  int phantoms_before = 0, phantoms_after = 0;
  for (const auto& l : unrestricted.result.optimized.landmarks)
    phantoms_before += !unrestricted.scene.map.Find(l.id);
  for (const auto& l : restricted.result.optimized.landmarks)
    phantoms_after += !restricted.scene.map.Find(l.id);
  std::printf("without vetting: %d phantoms; with the installed IDs: %d (%d detections dropped)\n",
              phantoms_before, phantoms_after, restricted.result.summary.not_installed);
  EXPECT_GT(phantoms_before, 0);  // the sequence does make misreads
  EXPECT_EQ(phantoms_after, 0);
  EXPECT_GT(restricted.result.summary.not_installed, 0);
}

}  // namespace
}  // namespace zenith::map

namespace zenith::map {
namespace {

// Two robots with different cameras and mounts map one ceiling together, each half of it:
// every frame through its own rig. Against the truth, next to one robot mapping the whole
// ceiling alone, and to the same frames mapped with one robot's camera for both (what a
// mapper with one calibration for the fleet did).
TEST(MapBuild, TwoRobotsWithDifferentCamerasMapOneCeiling) {
  sim::GridSceneOptions o;
  o.size_x_m = 8;
  o.size_y_m = 6;
  o.spacing_m = 1.6;
  o.spacing_y_m = 1.5;
  o.z_min_m = 2.7;
  o.z_max_m = 3.1;
  o.lamps = false;
  o.seed = 7;
  const sim::Scene scene = sim::MakeGridScene(o);
  CameraRig a{MakeIdealCamera(640, 480, 400.0), {}};
  a.robot.T_base_camera.translation().z() = 0.3;
  CameraRig b{MakeIdealCamera(800, 600, 330.0), {}};
  b.camera.distortion = {-0.12, 0.03, 0, 0, 0, 0, 0, 0};
  b.robot.T_base_camera = MakeBasePose(0.15, -0.05, 0.3);
  b.robot.T_base_camera.translation().z() = 0.45;
  const std::vector<CameraRig> rigs = {a, b};

  // Robot `rig` drives lanes from y0 to y1; its frames go to `frames`.
  auto drive = [&](std::size_t rig, double y0, double y1, std::vector<FrameObservation>* frames) {
    sim::LawnmowerOptions path;
    path.x1_m = 8;
    path.y0_m = y0;
    path.y1_m = y1;
    path.lane_spacing_m = 0.6;
    path.speed_mps = 1.0;
    path.frame_rate_hz = 10;
    detect::Detector detector;
    detector.SetCamera(rigs[rig].camera);
    for (const auto& p : sim::LawnmowerTrajectory(path)) {
      sim::RenderOptions render;
      render.seed = frames->size() + 1;
      const auto frame = sim::Render(
          scene, rigs[rig].camera,
          MakeBasePose(p.x_m, p.y_m, p.yaw_rad) * rigs[rig].robot.T_base_camera, render);
      FrameObservation f{static_cast<std::int64_t>(frames->size()), "",
                         detector.Detect(frame.image).landmarks};
      f.rig = rig;
      frames->push_back(std::move(f));
    }
  };
  std::vector<FrameObservation> together, alone;
  drive(0, 0.0, 3.3, &together);  // robot a: the first half and a lane of overlap
  drive(1, 2.7, 6.0, &together);  // robot b: the other half
  drive(0, 0.0, 6.0, &alone);     // robot a alone over everything

  MapBuildOptions options;
  options.reference_id = scene.map.landmarks.front().id;
  options.compute_covariance = false;
  const MapBuildResult two = BuildMap(together, rigs, scene.map.landmark_types, options);
  const MapBuildResult one = BuildMap(alone, a.camera, a.robot, scene.map.landmark_types, options);
  std::vector<FrameObservation> as_one = together;
  for (auto& f : as_one) f.rig = 0;
  const MapBuildResult single_model = BuildMap(as_one, rigs, scene.map.landmark_types, options);
  const Errors e_two = Compare(scene.map, two.optimized, true),
               e_one = Compare(scene.map, one.optimized, true),
               e_single = Compare(scene.map, single_model.optimized, true);
  std::printf(
      "two robots, own cameras: %d landmarks, position RMS %.2f mm, yaw RMS %.4f deg, height "
      "RMS %.2f mm\none robot alone: %d landmarks, position RMS %.2f mm, height RMS %.2f mm\n"
      "two robots, robot a's camera for both: %d landmarks, position RMS %.2f mm, height RMS "
      "%.2f mm\n",
      e_two.compared, e_two.position_rms_m * 1e3, e_two.yaw_rms_rad * 180 / M_PI,
      e_two.height_rms_m * 1e3, e_one.compared, e_one.position_rms_m * 1e3,
      e_one.height_rms_m * 1e3, e_single.compared, e_single.position_rms_m * 1e3,
      e_single.height_rms_m * 1e3);
  EXPECT_EQ(e_two.compared, static_cast<int>(scene.map.landmarks.size()));
  EXPECT_LE(e_two.position_rms_m, kMapPosition_m);  // the single robot's (the warehouse test)
  EXPECT_LE(e_two.yaw_rms_rad, kMapYaw_rad);
  EXPECT_LE(e_two.height_rms_m, kMapHeight_m);
  EXPECT_LE(e_two.position_rms_m, 2 * std::max(e_one.position_rms_m, 0.0005));
  EXPECT_GT(e_single.position_rms_m + e_single.height_rms_m,
            5 * (e_two.position_rms_m + e_two.height_rms_m));
  ASSERT_EQ(two.cameras.size(), 2u);
  EXPECT_EQ(two.cameras[1].fx_px, 330.0);
}

TEST(MapBuild, AFrameOfAnUnknownRigIsRefused) {
  std::vector<FrameObservation> frames(1);
  frames[0].source = "frame 0";
  frames[0].rig = 2;
  try {
    BuildMap(frames, {CameraRig{MakeIdealCamera(640, 480, 400.0), {}}}, {}, MapBuildOptions{});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 0: camera rig 2 (expected below 1)"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace zenith::map

namespace zenith::map {
namespace {

// A replayed stream with one well-established landmark moved 30 px: the gate removes those
// observations (and no honest one), so the map built from the stream keeps the landmark
// where it is; without the gate, the stream drags it.
TEST(ObservationGate, RemovesObservationsThatDisagreeWithAnEstablishedLandmark) {
  sim::GridSceneOptions o;
  o.size_x_m = 6;
  o.size_y_m = 4;
  o.spacing_m = 1.0;
  o.z_min_m = o.z_max_m = 2.8;
  o.lamps = false;
  o.seed = 3;
  sim::Scene scene = sim::MakeGridScene(o);
  scene.map.reference_id = scene.map.landmarks.front().id;
  const CameraModel camera = MakeIdealCamera(640, 480, 400.0);
  RobotConfig robot;
  robot.T_base_camera.translation().z() = 0.3;
  sim::LawnmowerOptions path;
  path.x1_m = 6;
  path.y1_m = 4;
  path.lane_spacing_m = 1.0;
  path.speed_mps = 1.0;
  path.frame_rate_hz = 3;
  const auto poses = sim::LawnmowerTrajectory(path);
  detect::Detector detector;
  detector.SetCamera(camera);
  std::vector<FrameObservation> honest;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const auto frame = sim::Render(
        scene, camera,
        MakeBasePose(poses[i].x_m, poses[i].y_m, poses[i].yaw_rad) * robot.T_base_camera, {});
    honest.push_back({static_cast<std::int64_t>(i), "", detector.Detect(frame.image).landmarks});
  }
  // The victim: a landmark in the middle, seen in many frames.
  const int victim = scene.map.landmarks[scene.map.landmarks.size() / 2].id;
  std::vector<FrameObservation> tampered;
  for (const auto& f : honest) {
    FrameObservation t = f;
    for (auto& d : t.landmarks) {
      if (d.id != victim) continue;
      d.center_px.x() += 30;
      for (auto& dot : d.dots) dot.center_px.x() += 30;
    }
    tampered.push_back(t);
  }
  LandmarkMap established = scene.map;  // the map as the mapper has it: well observed
  for (auto& l : established.landmarks) l.observations = 50;
  const std::vector<CameraRig> rigs = {{camera, robot}};
  const ObservationGate gate(established, rigs);
  int honest_gated = 0, victim_frames = 0, victim_gated = 0;
  std::vector<FrameObservation> replay = honest;
  for (std::size_t i = 0; i < honest.size(); ++i) {
    honest_gated += static_cast<int>(gate.Apply(honest[i]).gated.size());
    const GatedFrame g = gate.Apply(tampered[i]);
    const bool sees_victim =
        std::any_of(tampered[i].landmarks.begin(), tampered[i].landmarks.end(),
                    [&](const detect::Detection& d) { return d.id == victim; });
    victim_frames += sees_victim;
    victim_gated += std::count(g.gated.begin(), g.gated.end(), victim) > 0;
    replay.push_back(g.frame);
  }
  std::printf(
      "figure: gate: %d of %d frames with the moved landmark gated, %d honest observations gated\n",
      victim_gated, victim_frames, honest_gated);
  EXPECT_EQ(honest_gated, 0);
  EXPECT_GE(victim_gated, victim_frames * 9 / 10);
  // Built as the mapper builds, on its map, from the frames it keeps: a flood of replayed
  // frames has pushed the honest ones out. Gated and not.
  const std::vector<FrameObservation> ungated = tampered;
  const std::vector<FrameObservation> gated(replay.begin() + static_cast<long>(honest.size()),
                                            replay.end());
  MapBuildOptions options;
  options.reference_id = *scene.map.reference_id;
  const auto moved_by = [&](const std::vector<FrameObservation>& frames) {
    const LandmarkMap built =
        BuildMap(frames, rigs, scene.map.landmark_types, options, &established).optimized;
    // On an existing map, the map's own frame stays the world.
    const MapLandmark* got = built.Find(victim);
    const MapLandmark* truth = scene.map.Find(victim);
    return std::hypot(got->x_m - truth->x_m, got->y_m - truth->y_m);
  };
  const double gated_error_m = moved_by(gated), ungated_error_m = moved_by(ungated);
  std::printf("figure: gate: the moved landmark's map error %.4f m gated, %.4f m ungated\n",
              gated_error_m, ungated_error_m);
  EXPECT_LT(gated_error_m, kGatedMove_m);
  EXPECT_GT(ungated_error_m, kUngatedMoveAtLeast_m);
}

// An optimisation cut short by max_iterations is reported as such (the summary and the
// one-line report that `map build` prints), not served as if it had converged.
TEST(MapBuild, AnOptimisationCutShortSaysSo) {
  const test::Warehouse w = test::MakeWarehouse(1);
  MapBuildOptions options;
  options.reference_id = w.scene.map.landmarks.front().id;
  options.compute_covariance = false;
  const auto& types = w.scene.map.landmark_types;
  const MapBuildResult converged = BuildMap(w.frames, w.camera, w.robot, types, options);
  EXPECT_TRUE(converged.summary.converged) << converged.summary.termination;
  EXPECT_EQ(converged.summary.BriefReport().find("NOT CONVERGED"), std::string::npos);
  options.max_iterations = 1;
  const MapBuildResult cut = BuildMap(w.frames, w.camera, w.robot, types, options);
  EXPECT_FALSE(cut.summary.converged) << cut.summary.termination;
  EXPECT_NE(cut.summary.BriefReport().find("NOT CONVERGED"), std::string::npos)
      << cut.summary.BriefReport();
}

}  // namespace
}  // namespace zenith::map
