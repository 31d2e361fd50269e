// Localization: the planar model against a hand-built detection, then render -> detect
// -> locate against ground truth: accuracy, repeatability, tilt, covariance consistency.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include <ceres/autodiff_cost_function.h>

#include "zenith/camera_model/projection.hpp"
#include "zenith/detect/detector.hpp"
#include "zenith/geometry/pose.hpp"
#include "zenith/io/error.hpp"
#include "zenith/landmark/codec.hpp"
#include "zenith/localize/localizer.hpp"
#include "zenith/sim/renderer.hpp"

namespace zenith::localize {
namespace {

// Tolerances, each from what it bounds. At 2.5 m above the camera and f = 400 px one pixel
// is 6.25 mm on the ceiling; the detector's dot error is 0.031 px per axis at 2 DN noise
// (LocalizerOptions::dot_sigma_px), 0.2 mm per dot.
// The hand computation is written to six digits (0.529767 m): its rounding.
constexpr double kHandComputed_m = 1e-5;
constexpr double kHandComputedYaw_rad = 1e-6;  // the joint fit stops at steps below 1e-10
// Level frames: a landmark's 6 to 13 dots average the dot error to about 0.1 mm; the
// bounds are that with room for the weakest geometry in view (one landmark at the edge).
constexpr double kLevelMedian_m = 0.002, kLevelP95_m = 0.005;
constexpr double kLevelYawMedian_deg = 0.1, kLevelYawP95_deg = 0.3;
// Fresh noise on one pose: the spread the covariance predicts there is about 0.1 mm.
constexpr double kRepeatability_m = 0.001;
// Tilted 3 degrees: assumed level, the camera 2.5 m below looks 2.5 * tan(3 deg) = 131 mm
// off; the joint fit must remove all but a few millimetres of that, the planar model
// keeps it.
constexpr double kTiltedWorst_m = 0.010, kPlanarTiltedAtLeast_m = 0.05;
// One landmark and an IMU: the gravity vector gives roll and pitch exactly (the fit
// keeps them), the position as good as level frames'.
constexpr double kImuTilt_rad = 1e-9, kImuPosition_m = 0.003;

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
  EXPECT_NEAR(pose->x_m, 1.5, kHandComputed_m);
  EXPECT_NEAR(pose->y_m, 0.8, kHandComputed_m);
  EXPECT_NEAR(pose->yaw_rad, 0.2, 1e-9);  // the planar model's yaw is the in-image yaw
  EXPECT_EQ(pose->time_ns, 42);
  // The joint estimate reduces to it for one level landmark.
  const auto joint = localizer.Locate({d}, 42);
  ASSERT_TRUE(joint.has_value());
  EXPECT_NEAR(joint->x_m, 1.5, kHandComputed_m);
  EXPECT_NEAR(joint->y_m, 0.8, kHandComputed_m);
  EXPECT_NEAR(joint->yaw_rad, 0.2, kHandComputedYaw_rad);
  EXPECT_FALSE(joint->tilt_estimated);
}

// The localizer's Gauss-Newton Jacobian (central differences inside Locate) against the
// exact derivatives of the same model (automatic differentiation of the shared
// projection): the covariance it reports must be dot_sigma^2 (J^T J)^-1 of the exact J.
// A distorted lens, so that the distortion's derivatives count too.
struct DotPixel {
  Eigen::Vector3d point_world;
  const CameraModel* camera;
  Eigen::Isometry3d T_camera_base;
  template <typename T>
  bool operator()(const T* base, T* pixel) const {  // base: x, y, yaw of a level robot
    const T c = cos(base[2]), s = sin(base[2]);
    const T dx = T(point_world.x()) - base[0], dy = T(point_world.y()) - base[1];
    const T p_base[3] = {c * dx + s * dy, -s * dx + c * dy, T(point_world.z())};
    T p_camera[3];
    for (int i = 0; i < 3; ++i) {
      p_camera[i] = T(T_camera_base.translation()(i));
      for (int j = 0; j < 3; ++j) p_camera[i] += T(T_camera_base.linear()(i, j)) * p_base[j];
    }
    const T intrinsics[kIntrinsicCount] = {T(camera->fx_px), T(camera->fy_px), T(camera->cx_px),
                                           T(camera->cy_px), T(camera->skew_px)};
    T d[kDistortionCount];
    for (int i = 0; i < kDistortionCount; ++i) d[i] = T(camera->distortion[i]);
    ProjectToPixel(intrinsics, d, p_camera, false, pixel);
    return true;
  }
};

TEST(Localize, CovarianceComesFromTheExactJacobian) {
  LandmarkMap map;
  MapLandmark l;
  l.id = 530;
  l.x_m = 2.0, l.y_m = 1.0, l.z_m = 2.8, l.yaw_rad = 0.5;
  map.landmarks.push_back(l);
  CameraModel camera = MakeIdealCamera(640, 480, 400.0);
  camera.distortion = {-0.25, 0.08, 0.001, -0.0015, 0, 0, 0, 0};
  const Localizer localizer(map, camera, Robot());
  // Dots where a robot at (1.5, 0.8, yaw 0.2) sees them.
  const Eigen::Isometry3d T_camera_world =
      (MakeBasePose(1.5, 0.8, 0.2) * Robot().T_base_camera).inverse();
  const LandmarkType& type = *map.FindType(l.type);
  detect::Detection d;
  d.id = 530;
  d.pitch_px = 8.0;
  std::vector<Eigen::Vector3d> dots_world;
  for (int cell : {0, 3, 15, 6, 9}) {
    dots_world.push_back(l.T_world_landmark() * type.CellCenter_L(CellOfBit(cell)));
    const auto px = camera.Project(T_camera_world * dots_world.back());
    ASSERT_TRUE(px);
    d.dots.push_back({cell, *px + Eigen::Vector2d(0.03 * (cell % 3) - 0.02, 0.02 * (cell % 2))});
  }
  d.center_px = *camera.Project(T_camera_world * Eigen::Vector3d(l.x_m, l.y_m, l.z_m));
  const auto pose = localizer.Locate({d}, 0);
  ASSERT_TRUE(pose.has_value());
  ASSERT_FALSE(pose->tilt_estimated);  // one small landmark: x, y, yaw

  Eigen::MatrixXd J(2 * dots_world.size(), 3);
  const double base[3] = {pose->x_m, pose->y_m, pose->yaw_rad};
  for (std::size_t k = 0; k < dots_world.size(); ++k) {
    ceres::AutoDiffCostFunction<DotPixel, 2, 3> cost(
        new DotPixel{dots_world[k], &camera, Robot().T_base_camera.inverse()});
    double pixel[2], jacobian[6];
    const double* parameters[] = {base};
    double* jacobians[] = {jacobian};
    ASSERT_TRUE(cost.Evaluate(parameters, pixel, jacobians));
    J.row(2 * k) << jacobian[0], jacobian[1], jacobian[2];
    J.row(2 * k + 1) << jacobian[3], jacobian[4], jacobian[5];
  }
  const double sigma = LocalizerOptions{}.dot_sigma_px;
  const Eigen::Matrix3d expected = (J.transpose() * J).inverse() * sigma * sigma;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      // Central differences with the localizer's steps agree to about 1e-8 relative; a
      // wrong derivative (a sign, a missing term) is off by far more than 1e-5.
      const double scale = std::sqrt(expected(i, i) * expected(j, j));
      EXPECT_NEAR(pose->covariance(i, j), expected(i, j), 1e-5 * scale) << i << ", " << j;
    }
  }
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
  EXPECT_LE(p50, kLevelMedian_m);
  EXPECT_LE(p95, kLevelP95_m);
  EXPECT_LE(y50, kLevelYawMedian_deg);
  EXPECT_LE(y95, kLevelYawP95_deg);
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
  EXPECT_LE(sigma, kRepeatability_m);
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
  EXPECT_LE(worst, kTiltedWorst_m);
  // The paper's error source, for contrast.
  EXPECT_GT(Stats::Percentile(planar, 0.5), kPlanarTiltedAtLeast_m);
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
  LocateSummary imu_summary, level_summary;
  const auto with_imu = localizer.Locate(detections, 0, gravity_base, &imu_summary);
  const auto without = localizer.Locate(detections, 0, std::nullopt, &level_summary);
  ASSERT_TRUE(with_imu && without);
  EXPECT_EQ(imu_summary.tilt, LocateSummary::Tilt::kFromImu);
  EXPECT_EQ(level_summary.tilt, LocateSummary::Tilt::kLevel);  // one small landmark
  EXPECT_TRUE(imu_summary.converged && level_summary.converged);
  EXPECT_GT(imu_summary.iterations, 0);
  EXPECT_NEAR(with_imu->roll_rad, roll, kImuTilt_rad);
  EXPECT_NEAR(with_imu->pitch_rad, pitch, kImuTilt_rad);
  const double error_imu = std::hypot(with_imu->x_m - x, with_imu->y_m - y);
  const double error_level = std::hypot(without->x_m - x, without->y_m - y);
  std::printf("one landmark, tilt 2.9 deg: with IMU %.2f mm, assumed level %.1f mm\n",
              error_imu * 1e3, error_level * 1e3);
  EXPECT_LT(error_imu, kImuPosition_m);
  EXPECT_GT(error_level, kPlanarTiltedAtLeast_m);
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

// A localizer whose map grows (as chaining grows it) locates as one over the whole map;
// a landmark it holds already, or one of an unknown type, is refused by name.
TEST(Localize, LandmarksAddedLocateAsTheWholeMap) {
  const World w;
  const Localizer whole(w.scene.map, w.camera, Robot());
  LandmarkMap first = w.scene.map;
  first.landmarks.resize(1);
  first.reference_id = first.landmarks.front().id;
  Localizer grown(first, w.camera, Robot());
  for (std::size_t i = 1; i < w.scene.map.landmarks.size(); ++i)
    grown.AddLandmark(w.scene.map.landmarks[i]);
  EXPECT_EQ(grown.map().landmarks.size(), w.scene.map.landmarks.size());
  RobotPose from_whole, from_grown;
  ASSERT_TRUE(Trial(w, whole, 1.7, 1.2, 0.4, 0, 0, 7, &from_whole));
  ASSERT_TRUE(Trial(w, grown, 1.7, 1.2, 0.4, 0, 0, 7, &from_grown));
  EXPECT_EQ(from_whole.x_m, from_grown.x_m);
  EXPECT_EQ(from_whole.y_m, from_grown.y_m);
  EXPECT_EQ(from_whole.yaw_rad, from_grown.yaw_rad);

  try {
    grown.AddLandmark(w.scene.map.landmarks[1]);
    ADD_FAILURE() << "a landmark already in the map was added";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("already in the map"), std::string::npos) << e.what();
  }
  MapLandmark unknown_type;
  for (int id = 1; !unknown_type.id; ++id)
    if (IsValidId(id) && !w.scene.map.Find(id)) unknown_type.id = id;
  unknown_type.type = "missing";
  try {
    grown.AddLandmark(unknown_type);
    ADD_FAILURE() << "a landmark of an unknown type was added";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown landmark type 'missing'"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(grown.map().landmarks.size(), w.scene.map.landmarks.size());
}

}  // namespace
}  // namespace zenith::localize
