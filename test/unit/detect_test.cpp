// Render-then-detect: the simulator draws landmarks through a known camera, the detector
// must find them back. Sweeps over distance (image pitch), yaw, tilt, noise, blur and
// clutter, with recall and error asserted against named tolerances.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "zenith/detect/detector.hpp"
#include "zenith/geometry/pose.hpp"
#include "zenith/geometry/robot_config.hpp"
#include "zenith/sim/renderer.hpp"
#include "zenith/sim/scenario.hpp"

namespace zenith {
namespace {

constexpr double kFocalPx = 400.0;

struct Trial {
  double pitch_px = 8.0;
  double yaw_rad = 0.0;
  double tilt_deg = 0.0;
  double noise_dn = 2.0;
  double blur_px = 0.6;
  bool clutter = false;  // lamps, sunlight, specks
  std::uint64_t seed = 1;
};

struct Outcome {
  Trial trial;
  int id = 0;
  bool visible = false;
  bool found = false;
  bool wrong_id = false;
  int false_landmarks = 0;
  double center_error_px = 0.0;
  double yaw_error_rad = 0.0;
  std::vector<double> dot_errors_px;
};

// One landmark of a random valid ID; the camera looks up from below it, offset at random
// inside the image; exposure compensates the distance as an auto-exposure would.
Outcome RunTrial(const Trial& t) {
  std::mt19937_64 rng(t.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto ids = AllValidIds();
  sim::Scene scene;
  MapLandmark landmark;
  landmark.id = ids[rng() % ids.size()];
  const double height_m = kFocalPx * 0.05 / t.pitch_px;
  landmark.z_m = height_m;
  landmark.yaw_rad = t.yaw_rad;
  scene.map.landmarks.push_back(landmark);
  const CameraModel camera = MakeIdealCamera(640, 480, kFocalPx);
  // Keep the landmark (4 pitches across, plus margin) inside the image.
  const double reach_u = (320 - 3.5 * t.pitch_px) / kFocalPx * height_m;
  const double reach_v = (240 - 3.5 * t.pitch_px) / kFocalPx * height_m;
  const double x = (unit(rng) * 2 - 1) * 0.8 * reach_u, y = (unit(rng) * 2 - 1) * 0.8 * reach_v;
  const double tilt = t.tilt_deg * M_PI / 180, tilt_dir = unit(rng) * 2 * M_PI;
  const Eigen::Isometry3d T_world_camera =
      MakeBasePose(-x, -y, 0.0, tilt * std::cos(tilt_dir), tilt * std::sin(tilt_dir));
  sim::RenderOptions options;
  options.read_noise_dn = t.noise_dn;
  options.blur_sigma_px = t.blur_px;
  options.exposure = std::pow(height_m / options.reference_distance_m, 2);
  options.seed = t.seed;
  if (t.clutter) {
    options.sun_patches = 1;
    options.specks = 15;
    sim::CeilingLamp tube;
    tube.center_world_m = {0.12 + 0.3 * unit(rng), 0.1, height_m + 0.01};
    tube.yaw_rad = unit(rng) * M_PI;
    tube.length_m = 0.6;
    scene.lamps.push_back(tube);
    sim::CeilingLamp downlight;
    downlight.shape = sim::CeilingLamp::Shape::kDownlight;
    downlight.center_world_m = {-0.25, -0.2, height_m + 0.01};
    scene.lamps.push_back(downlight);
  }
  const sim::RenderedFrame frame = sim::Render(scene, camera, T_world_camera, options);
  Outcome out;
  out.trial = t;
  out.id = landmark.id;
  const sim::LandmarkTruth* truth = frame.landmarks.empty() ? nullptr : &frame.landmarks.front();
  out.visible = truth && truth->fully_visible;
  detect::Detector detector;
  const detect::DetectionResult result = detector.Detect(frame.image);
  for (const auto& d : result.landmarks) {
    if (truth && (d.center_px - truth->center_px).norm() < 2 * t.pitch_px) {
      if (d.id != truth->id) {
        out.wrong_id = true;
        continue;
      }
      out.found = true;
      out.center_error_px = (d.center_px - truth->center_px).norm();
      out.yaw_error_rad = std::abs(WrapAngle(d.yaw_image_rad - truth->yaw_image_rad));
      for (const auto& dot : d.dots) {
        for (const auto& true_dot : truth->dots) {
          if (true_dot.cell == dot.cell)
            out.dot_errors_px.push_back((dot.center_px - true_dot.center_px).norm());
        }
      }
    } else {
      ++out.false_landmarks;
    }
  }
  return out;
}

struct Sweep {
  int visible = 0, found = 0, wrong = 0, false_landmarks = 0;
  double dot_sq_sum = 0.0;
  int dot_count = 0;
  double worst_center_px = 0.0, worst_yaw_rad = 0.0;
  int reported = 0;
  void Add(const Outcome& o) {
    if (!o.visible) return;
    if ((!o.found || o.wrong_id || o.false_landmarks) && reported++ < 8) {
      std::printf(
          "  %s: id %d pitch %.1f px yaw %.3f tilt %.1f deg noise %.1f blur %.1f clutter %d seed "
          "%llu\n",
          o.wrong_id ? "wrong id"
          : o.found  ? "false landmark"
                     : "missed",
          o.id, o.trial.pitch_px, o.trial.yaw_rad, o.trial.tilt_deg, o.trial.noise_dn,
          o.trial.blur_px, o.trial.clutter, static_cast<unsigned long long>(o.trial.seed));
    }
    ++visible;
    found += o.found;
    wrong += o.wrong_id;
    false_landmarks += o.false_landmarks;
    worst_center_px = std::max(worst_center_px, o.center_error_px);
    worst_yaw_rad = std::max(worst_yaw_rad, o.yaw_error_rad);
    for (double e : o.dot_errors_px) {
      dot_sq_sum += e * e;
      ++dot_count;
    }
  }
  double recall() const { return visible ? static_cast<double>(found) / visible : 0.0; }
  double dot_rms_px() const { return dot_count ? std::sqrt(dot_sq_sum / dot_count) : 0.0; }
};

// Figures from the detection issue.
constexpr double kCleanRecall = 0.995;
constexpr double kClutterRecall = 0.98;
constexpr double kDotRmsPx = 0.1;  // at noise sigma 2 DN
// A grid centre from >= 4 dots at <= 0.1 px each; generous for 4 px pitch.
constexpr double kCenterTolerancePx = 0.25;
constexpr double kYawToleranceRad = 0.02;

TEST(DetectSweep, CleanScenesOverDistanceYawAndTilt) {
  Sweep sweep;
  std::uint64_t seed = 100;
  for (double pitch : {4.0, 5.0, 6.5, 8.0, 11.0, 15.0, 20.0}) {
    for (int yaw_step = 0; yaw_step < 24; ++yaw_step) {
      for (double tilt : {0.0, 2.5, 5.0}) {
        Trial t;
        t.pitch_px = pitch;
        t.yaw_rad = WrapAngle(yaw_step * M_PI / 12 + 0.01);
        t.tilt_deg = tilt;
        t.seed = seed++;
        sweep.Add(RunTrial(t));
      }
    }
  }
  ASSERT_GT(sweep.visible, 450);
  EXPECT_GE(sweep.recall(), kCleanRecall) << sweep.found << " of " << sweep.visible;
  EXPECT_EQ(sweep.wrong, 0);
  EXPECT_EQ(sweep.false_landmarks, 0);
  EXPECT_LE(sweep.dot_rms_px(), kDotRmsPx);
  EXPECT_LE(sweep.worst_center_px, kCenterTolerancePx);
  EXPECT_LE(sweep.worst_yaw_rad, kYawToleranceRad);
  std::printf(
      "clean: recall %.4f (%d/%d), dot RMS %.4f px, worst centre %.3f px, worst yaw %.4f rad\n",
      sweep.recall(), sweep.found, sweep.visible, sweep.dot_rms_px(), sweep.worst_center_px,
      sweep.worst_yaw_rad);
}

TEST(DetectSweep, NoiseAndBlur) {
  Sweep sweep;
  std::uint64_t seed = 5000;
  for (double noise : {0.0, 2.0, 4.0}) {
    for (double blur : {0.3, 0.6, 1.0}) {
      for (int i = 0; i < 20; ++i) {
        Trial t;
        t.pitch_px = 6.0 + i % 5 * 2.0;
        t.yaw_rad = (i * 0.61) - M_PI;
        t.noise_dn = noise;
        t.blur_px = blur;
        t.seed = seed++;
        sweep.Add(RunTrial(t));
      }
    }
  }
  EXPECT_GE(sweep.recall(), kCleanRecall) << sweep.found << " of " << sweep.visible;
  EXPECT_EQ(sweep.wrong, 0);
  EXPECT_EQ(sweep.false_landmarks, 0);
}

TEST(DetectSweep, DotCentroidErrorAtTwoDnNoise) {
  Sweep sweep;
  for (int i = 0; i < 200; ++i) {
    Trial t;
    t.pitch_px = 6.0 + (i % 8);
    t.yaw_rad = i * 0.37;
    t.seed = 9000 + i;
    sweep.Add(RunTrial(t));
  }
  // Over the dots of the landmarks found, which must be (nearly) all of them: an error
  // over nothing found would pass.
  EXPECT_GE(sweep.recall(), kCleanRecall) << sweep.found << " of " << sweep.visible;
  EXPECT_GE(sweep.dot_count, 3 * sweep.found);  // at least the reference dots of each
  EXPECT_LE(sweep.dot_rms_px(), kDotRmsPx);
  std::printf("dot centroid RMS error %.4f px over %d dots\n", sweep.dot_rms_px(), sweep.dot_count);
}

TEST(DetectSweep, LampsSunlightAndSpecks) {
  Sweep sweep;
  for (int i = 0; i < 400; ++i) {
    Trial t;
    t.pitch_px = 5.0 + (i % 11);
    t.yaw_rad = i * 0.29;
    t.tilt_deg = (i % 3) * 2.0;
    t.clutter = true;
    t.seed = 20000 + i;
    sweep.Add(RunTrial(t));
  }
  EXPECT_GE(sweep.recall(), kClutterRecall) << sweep.found << " of " << sweep.visible;
  EXPECT_EQ(sweep.wrong, 0);
  EXPECT_EQ(sweep.false_landmarks, 0);
  std::printf("clutter: recall %.4f (%d/%d)\n", sweep.recall(), sweep.found, sweep.visible);
}

// 1000 frames of lamps (tubes and downlights), sunlight, smooth glows and specks without a
// landmark: the landmarks the detector reports in them.
int FalseLandmarksInNegativeFrames(const detect::Detector& detector) {
  const CameraModel camera = MakeIdealCamera(640, 480, kFocalPx);
  int false_landmarks = 0;
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 1000; ++i) {
    sim::Scene scene;
    for (int k = 0; k < 4; ++k) {
      sim::CeilingLamp lamp;
      lamp.shape = k % 2 ? sim::CeilingLamp::Shape::kTube : sim::CeilingLamp::Shape::kDownlight;
      lamp.center_world_m = {(unit(rng) - 0.5) * 3, (unit(rng) - 0.5) * 2, 2.8};
      lamp.yaw_rad = unit(rng) * M_PI;
      scene.lamps.push_back(lamp);
    }
    sim::RenderOptions options;
    options.sun_patches = static_cast<int>(i % 3);
    options.specks = 40;
    options.glows = static_cast<int>(i % 2);  // every other frame, up to half full scale
    options.glow_level_dn = 128.0;
    options.seed = 1000 + i;
    const auto frame = sim::Render(scene, camera, Eigen::Isometry3d::Identity(), options);
    false_landmarks += static_cast<int>(detector.Detect(frame.image).landmarks.size());
  }
  return false_landmarks;
}

// Printed sheets without a map: every valid ID counts. Measured: 1 in these 1000 frames
// (frame 909, ID 1024: four specks of 3.5 px at 11.7 px pitch, a landmark of one data
// dot in every respect), 1 in 4000 more (another seed); 0 in all 5000 at the contrast
// floor of 8 %, which missed 16 % of rational_110's landmarks before the smoothed look. A map
// (localization) or `map build --min-observations` (3 frames) leaves such a coincidence out.
TEST(DetectSweep, NegativeFramesWithoutAMap) {
  EXPECT_LE(FalseLandmarksInNegativeFrames(detect::Detector()), 1);
}

// LED boards (80 mm pitch, 10 mm LEDs): dots far apart for their size, so a few specks
// make a plausible board more easily. With the map of an installation with random IDs
// (the dim_leds scenario's 63), measured: 0 in these 1000 frames, 11 in 4000 of another
// seed (9 at the 8 % floor), 9 of them ID 128, a single data dot (three specks as
// references and one more) and 2 ID 36; IDs of one data dot are the weakest
// (`zenith landmark ids --min-dots 2` leaves them out).
TEST(DetectSweep, NegativeFramesWithAnLedBoardMap) {
  detect::Detector detector;
  detector.SetMap(sim::MakeScenario("dim_leds", 1, 7).scene.map);
  EXPECT_LE(FalseLandmarksInNegativeFrames(detector), 1);
}

}  // namespace
}  // namespace zenith
