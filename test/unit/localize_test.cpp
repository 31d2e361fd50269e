// Localization: the planar model against a hand-built detection, then render -> detect
// -> locate against ground truth: accuracy, repeatability, tilt, covariance consistency.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "zenith/geometry/pose.hpp"
#include "zenith/io/error.hpp"
#include "zenith/localize/localizer.hpp"
#include "zenith/sim/renderer.hpp"

namespace zenith::localize {
namespace {

RobotConfig Robot() {
  RobotConfig robot;
  robot.T_base_camera.translation() = Eigen::Vector3d(0, 0, 0.3);
  return robot;
}

// The planar model by hand: robot at (1.5, 0.8), yaw 0.2, camera 0.3 m up, landmark
// (2.0, 1.0, 2.8) yaw 0.5 -> landmark 2.5 m above the camera at (0.529767, 0.096679) m
// in the camera frame, in-image yaw 0.3 rad.
TEST(PlanarModel, HandComputedPose) {
  LandmarkMap map;
  MapLandmark l;
  l.id = 530;
  l.x_m = 2.0;
  l.y_m = 1.0;
  l.z_m = 2.8;
  l.yaw_rad = 0.5;
  map.landmarks.push_back(l);
  const CameraModel camera = MakeIdealCamera(640, 480, 400.0);
  const Localizer localizer(map, camera, Robot());
  const Eigen::Vector2d centre_m(0.529767, 0.096679);  // rotate (0.5, 0.2) by -0.2
  detect::Detection d;
  d.id = 530;
  d.pitch_px = 8.0;
  const auto pixel = [&](Eigen::Vector2d offset_m) {
    return Eigen::Vector2d(319.5 + 400 * offset_m.x() / 2.5, 239.5 + 400 * offset_m.y() / 2.5);
  };
  d.center_px = pixel(centre_m);
  const double a = 0.3;  // in-image yaw
  for (int cell : {0, 3, 15, 6}) {
    const Eigen::Vector2d L((cell % 4 - 1.5) * 0.05, (cell / 4 - 1.5) * 0.05);
    d.dots.push_back(
        {cell, pixel(centre_m + Eigen::Vector2d(std::cos(a) * L.x() - std::sin(a) * L.y(),
                                                std::sin(a) * L.x() + std::cos(a) * L.y()))});
  }
  const auto pose = localizer.LocatePlanar(d, 42);
  ASSERT_TRUE(pose.has_value());
  EXPECT_NEAR(pose->x_m, 1.5, 1e-5);
  EXPECT_NEAR(pose->y_m, 0.8, 1e-5);
  EXPECT_NEAR(pose->yaw_rad, 0.2, 1e-9);
  EXPECT_EQ(pose->time_ns, 42);
  // The joint estimate reduces to it for one level landmark.
  const auto joint = localizer.Locate({d}, 42);
  ASSERT_TRUE(joint.has_value());
  EXPECT_NEAR(joint->x_m, 1.5, 1e-5);
  EXPECT_NEAR(joint->y_m, 0.8, 1e-5);
  EXPECT_NEAR(joint->yaw_rad, 0.2, 1e-6);
  EXPECT_FALSE(joint->tilt_estimated);
}

struct Stats {
  std::vector<double> position_m, yaw_rad, nees;
  static double Percentile(std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[std::min(v.size() - 1, static_cast<std::size_t>(q * v.size()))];
  }
};

struct World {
  sim::Scene scene;
  CameraModel camera = MakeIdealCamera(640, 480, 400.0);
  World() {
    sim::GridSceneOptions o;
    o.size_x_m = 4;
    o.size_y_m = 3;
    o.spacing_m = 0.8;
    o.z_min_m = o.z_max_m = 2.8;  // 2.5 m above the camera
    o.lamps = false;
    scene = sim::MakeGridScene(o);
  }
};

// Renders the robot at a pose, detects, locates. Returns false if no pose.
bool Trial(const World& w, const Localizer& localizer, double x, double y, double yaw, double roll,
           double pitch, std::uint64_t seed, RobotPose* pose, int* landmarks = nullptr) {
  sim::RenderOptions render;
  render.seed = seed;
  const auto frame = sim::Render(
      w.scene, w.camera, MakeBasePose(x, y, yaw, roll, pitch) * Robot().T_base_camera, render);
  detect::Detector detector;
  detector.SetMap(w.scene.map);
  const auto detections = detector.Detect(frame.image);
  if (landmarks) *landmarks = static_cast<int>(detections.landmarks.size());
  const auto p = localizer.Locate(detections.landmarks, 0);
  if (!p) return false;
  *pose = *p;
  return true;
}

TEST(Localize, LevelCameraAccuracy) {
  const World w;
  const Localizer localizer(w.scene.map, w.camera, Robot());
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Stats s;
  for (int i = 0; i < 200; ++i) {
    const double x = 0.4 + 3.2 * unit(rng), y = 0.4 + 2.2 * unit(rng),
                 yaw = (2 * unit(rng) - 1) * M_PI;
    RobotPose pose;
    if (!Trial(w, localizer, x, y, yaw, 0, 0, 100 + i, &pose)) continue;
    s.position_m.push_back(std::hypot(pose.x_m - x, pose.y_m - y));
    s.yaw_rad.push_back(std::abs(WrapAngle(pose.yaw_rad - yaw)));
  }
  ASSERT_GT(s.position_m.size(), 190u);
  const double p50 = Stats::Percentile(s.position_m, 0.5),
               p95 = Stats::Percentile(s.position_m, 0.95);
  const double y50 = Stats::Percentile(s.yaw_rad, 0.5) * 180 / M_PI,
               y95 = Stats::Percentile(s.yaw_rad, 0.95) * 180 / M_PI;
  std::printf(
      "level: position median %.2f mm, p95 %.2f mm; yaw median %.3f deg, p95 %.3f deg (%zu "
      "poses)\n",
      p50 * 1e3, p95 * 1e3, y50, y95, s.position_m.size());
  EXPECT_LE(p50, 0.002);
  EXPECT_LE(p95, 0.005);
  EXPECT_LE(y50, 0.1);
  EXPECT_LE(y95, 0.3);
}

TEST(Localize, RepeatabilityOverFreshNoise) {
  const World w;
  const Localizer localizer(w.scene.map, w.camera, Robot());
  std::vector<double> xs, ys;
  for (int i = 0; i < 100; ++i) {
    RobotPose pose;
    ASSERT_TRUE(Trial(w, localizer, 1.9, 1.3, 0.4, 0, 0, 5000 + i, &pose));
    xs.push_back(pose.x_m);
    ys.push_back(pose.y_m);
  }
  const auto stddev = [](const std::vector<double>& v) {
    double mean = 0, sq = 0;
    for (double x : v) mean += x;
    mean /= v.size();
    for (double x : v) sq += (x - mean) * (x - mean);
    return std::sqrt(sq / (v.size() - 1));
  };
  const double sigma = std::hypot(stddev(xs), stddev(ys));
  std::printf("repeatability: %.3f mm (100 frames)\n", sigma * 1e3);
  EXPECT_LE(sigma, 0.001);
}

TEST(Localize, TiltedThreeDegreesWithTwoOrMoreLandmarks) {
  const World w;
  const Localizer localizer(w.scene.map, w.camera, Robot());
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<double> joint, planar;
  for (int i = 0; i < 60; ++i) {
    const double x = 0.8 + 2.4 * unit(rng), y = 0.8 + 1.4 * unit(rng),
                 yaw = (2 * unit(rng) - 1) * M_PI;
    const double dir = 2 * M_PI * unit(rng), tilt = 3.0 * M_PI / 180;
    RobotPose pose;
    int seen = 0;
    if (!Trial(w, localizer, x, y, yaw, tilt * std::cos(dir), tilt * std::sin(dir), 700 + i, &pose,
               &seen))
      continue;
    if (seen < 2) continue;
    joint.push_back(std::hypot(pose.x_m - x, pose.y_m - y));
    // The planar model on the same frame: level assumed.
    sim::RenderOptions render;
    render.seed = 700 + i;
    const auto frame = sim::Render(
        w.scene, w.camera,
        MakeBasePose(x, y, yaw, tilt * std::cos(dir), tilt * std::sin(dir)) * Robot().T_base_camera,
        render);
    detect::Detector detector;
    detector.SetMap(w.scene.map);
    const auto d = detector.Detect(frame.image);
    if (const auto p = localizer.LocatePlanar(d.landmarks.front(), 0))
      planar.push_back(std::hypot(p->x_m - x, p->y_m - y));
  }
  ASSERT_GT(joint.size(), 30u);
  const double worst = *std::max_element(joint.begin(), joint.end());
  std::printf(
      "tilt 3 deg: joint median %.2f mm, worst %.2f mm; planar median %.1f mm (%zu poses)\n",
      Stats::Percentile(joint, 0.5) * 1e3, worst * 1e3, Stats::Percentile(planar, 0.5) * 1e3,
      joint.size());
  EXPECT_LE(worst, 0.010);
  EXPECT_GT(Stats::Percentile(planar, 0.5), 0.05);  // the paper's error source, for contrast
}

// One landmark cannot fix the tilt; an IMU's gravity vector can.
TEST(Localize, GravityFromAnImuCorrectsTiltWithOneLandmark) {
  const World w;
  const Localizer localizer(w.scene.map, w.camera, Robot());
  const MapLandmark& l = w.scene.map.landmarks[6];
  const double roll = 0.03, pitch = -0.04, yaw = 0.7;
  const double x = l.x_m - 0.05, y = l.y_m + 0.04;
  const Eigen::Isometry3d T_world_base = MakeBasePose(x, y, yaw, roll, pitch);
  sim::Scene one = w.scene;
  one.map.landmarks = {l};
  const auto frame = sim::Render(one, w.camera, T_world_base * Robot().T_base_camera, {});
  detect::Detector detector;
  detector.SetMap(w.scene.map);
  const auto detections = detector.Detect(frame.image).landmarks;
  ASSERT_EQ(detections.size(), 1u);
  const Eigen::Vector3d gravity_base =
      T_world_base.linear().transpose() * Eigen::Vector3d(0, 0, -1);
  const auto with_imu = localizer.Locate(detections, 0, gravity_base);
  const auto without = localizer.Locate(detections, 0);
  ASSERT_TRUE(with_imu && without);
  EXPECT_NEAR(with_imu->roll_rad, roll, 1e-9);
  EXPECT_NEAR(with_imu->pitch_rad, pitch, 1e-9);
  const double error_imu = std::hypot(with_imu->x_m - x, with_imu->y_m - y);
  const double error_level = std::hypot(without->x_m - x, without->y_m - y);
  std::printf("one landmark, tilt 2.9 deg: with IMU %.2f mm, assumed level %.1f mm\n",
              error_imu * 1e3, error_level * 1e3);
  EXPECT_LT(error_imu, 0.003);
  EXPECT_GT(error_level, 0.05);
}

TEST(Localize, CovarianceIsConsistent) {
  const World w;
  const Localizer localizer(w.scene.map, w.camera, Robot());
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double nees_sum = 0;
  int n = 0;
  for (int i = 0; i < 520 && n < 500; ++i) {
    const double x = 0.4 + 3.2 * unit(rng), y = 0.4 + 2.2 * unit(rng),
                 yaw = (2 * unit(rng) - 1) * M_PI;
    RobotPose pose;
    if (!Trial(w, localizer, x, y, yaw, 0, 0, 9000 + i, &pose)) continue;
    const Eigen::Vector3d e(pose.x_m - x, pose.y_m - y, WrapAngle(pose.yaw_rad - yaw));
    nees_sum += e.dot(pose.covariance.ldlt().solve(e));
    ++n;
  }
  ASSERT_EQ(n, 500);
  // n * mean NEES ~ chi-square with 3n degrees of freedom: 95 % band for n = 500.
  const double mean = nees_sum / n;
  std::printf("NEES mean %.3f over %d trials (95%% band 2.79 .. 3.22)\n", mean, n);
  EXPECT_GE(mean, 2.79);
  EXPECT_LE(mean, 3.22);
}

TEST(Localize, BadInputIsClear) {
  const World w;
  const Localizer localizer(w.scene.map, w.camera, Robot());
  detect::Detection unknown;
  unknown.id = 2;  // not in the grid scene's IDs (they have at least two data dots)
  EXPECT_FALSE(localizer.Locate({unknown}, 0).has_value());
  EXPECT_FALSE(localizer.Locate({}, 0).has_value());
  LandmarkMap broken = w.scene.map;
  broken.landmarks.front().type = "missing";
  EXPECT_THROW(Localizer(broken, w.camera, Robot()), InputError);
  CameraModel bad = w.camera;
  bad.fx_px = -1;
  EXPECT_THROW(Localizer(w.scene.map, bad, Robot()), InputError);
}

}  // namespace
}  // namespace zenith::localize
