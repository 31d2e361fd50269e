// The localizer's predicted search (LocalizeFrame, Detector::CheckPredicted): what it
// adds to the poses, and what it must not find. The recall it reaches per scenario is in
// the scenario matrix (detect_scenario_test.cpp, "localized").
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "support/scenario_reading.hpp"
#include "zenith/detect/detector.hpp"
#include "zenith/io/error.hpp"
#include "zenith/landmark/codec.hpp"
#include "zenith/localize/localizer.hpp"
#include "zenith/localize/predicted_search.hpp"
#include "zenith/sim/scenario.hpp"

namespace zenith {
namespace {

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * v.size()))];
}

struct PoseErrors {
  std::vector<double> position_mm;
  int poses = 0, predicted_landmarks = 0;
};

// Every frame of the scenario localized on its own, with the predicted search or without.
PoseErrors Localize(const sim::Scenario& scenario, bool predicted_search) {
  const detect::Detector detector = test::ScenarioDetector(scenario);
  const localize::Localizer localizer = test::ScenarioLocalizer(scenario);
  localize::PredictedSearchOptions options;
  options.enabled = predicted_search;
  PoseErrors errors;
  for (const auto& f : scenario.frames) {
    const sim::RenderedFrame frame =
        sim::Render(scenario.scene, scenario.camera, f.T_world_camera, f.render);
    const auto read = localize::LocalizeFrame(frame.image, detector, localizer, 0, options);
    errors.predicted_landmarks += read.predicted_landmarks;
    if (!read.pose) continue;
    ++errors.poses;
    errors.position_mm.push_back(
        1e3 * (read.pose->T_world_camera.translation() - f.T_world_camera.translation())
                  .head<2>()
                  .norm());
  }
  return errors;
}

// The landmarks the search adds are read at the noise floor (the faintest dots at 3
// standard deviations) or beside clutter, and the localizer weighs their dots by their
// measured spread: the poses they join must not get worse. Measured (40 frames each,
// seed 7), camera position error p50 / p95, in mm, the same without and with the search:
// rational_110 0.175 / 0.388 (13 landmarks added), clutter_glow 0.499 / 1.315 (14),
// wide_lens_strong 0.163 / 0.450 (1). Unweighted, clutter_glow's went to 0.546 / 1.548:
// two landmarks on a glow's flank, their dots pulled uphill by up to 0.8 px.
TEST(PredictedSearch, PosesStayAsGoodWithTheLandmarksItFinds) {
  for (const char* name : {"rational_110", "clutter_glow", "wide_lens_strong"}) {
    const sim::Scenario scenario = sim::MakeScenario(name, 40, 7);
    const PoseErrors without = Localize(scenario, false), with = Localize(scenario, true);
    const double p50_without = Percentile(without.position_mm, 0.5),
                 p95_without = Percentile(without.position_mm, 0.95);
    const double p50_with = Percentile(with.position_mm, 0.5),
                 p95_with = Percentile(with.position_mm, 0.95);
    std::printf(
        "%-18s poses %d -> %d, landmarks added %d, position error p50 %.3f -> %.3f mm, "
        "p95 %.3f -> %.3f mm\n",
        name, without.poses, with.poses, with.predicted_landmarks, p50_without, p50_with,
        p95_without, p95_with);
    EXPECT_EQ(without.predicted_landmarks, 0) << name;
    EXPECT_GE(with.poses, without.poses) << name;
    EXPECT_LE(p50_with, 1.1 * p50_without + 0.02) << name;
    EXPECT_LE(p95_with, 1.1 * p95_without + 0.05) << name;
  }
  // Where the detector alone finds every landmark, the search has nothing to add.
  const PoseErrors clean = Localize(sim::MakeScenario("level_clean", 20, 7), true);
  EXPECT_EQ(clean.predicted_landmarks, 0);
}

// Frame 0 of level_clean with its true pose, and the detections of it less those of
// `without_id` (as if the detector had missed it).
struct TrueView {
  sim::Scenario scenario = sim::MakeScenario("level_clean", 1, 7);
  sim::RenderedFrame frame;
  detect::Detector detector = test::ScenarioDetector(scenario);
  detect::DetectionResult detection;
  localize::RobotPose pose;

  TrueView() {
    const auto& f = scenario.frames[0];
    frame = sim::Render(scenario.scene, scenario.camera, f.T_world_camera, f.render);
    detection = detector.Detect(frame.image);
    pose.T_world_camera = f.T_world_camera;
  }
  // The landmark of the frame, fully visible, with the widest pitch.
  const sim::LandmarkTruth& Widest() const {
    const sim::LandmarkTruth* widest = nullptr;
    for (const auto& t : frame.landmarks)
      if (t.fully_visible && (!widest || t.pitch_px > widest->pitch_px)) widest = &t;
    return *widest;
  }
  void Forget(int id) {
    auto& found = detection.landmarks;
    found.erase(std::remove_if(found.begin(), found.end(),
                               [id](const detect::Detection& d) { return d.id == id; }),
                found.end());
  }
};

TEST(PredictedSearch, FindsAMissedLandmarkWhereThePosePutsIt) {
  TrueView view;
  const sim::LandmarkTruth& truth = view.Widest();
  view.Forget(truth.id);
  const localize::Localizer localizer(view.scenario.scene.map, view.scenario.camera,
                                      view.scenario.robot);
  const auto search = localize::SearchPredicted(view.frame.image, view.detector, localizer,
                                                view.pose, view.detection);
  EXPECT_EQ(search.looked_for, 1);
  ASSERT_EQ(search.found.size(), 1u);
  EXPECT_EQ(search.found[0].id, truth.id);
  EXPECT_LT((search.found[0].center_px - truth.center_px).norm(), 0.1);
}

// The map holds a landmark in view that the ceiling does not: nothing is found there.
TEST(PredictedSearch, FindsNothingWhereTheMapHoldsALandmarkTheCeilingLacks) {
  TrueView view;
  LandmarkMap map = view.scenario.scene.map;
  // Between four landmarks of the 1 m grid, under the camera's view.
  const Eigen::Vector3d camera = view.pose.T_world_camera.translation();
  MapLandmark phantom;
  phantom.x_m = std::floor(camera.x()) + 0.5;
  phantom.y_m = std::floor(camera.y()) + 0.5;
  phantom.z_m = 2.8;
  for (int id : AllValidIds()) {
    if (!map.Find(id)) {
      phantom.id = id;
      break;
    }
  }
  map.landmarks.push_back(phantom);
  const localize::Localizer localizer(map, view.scenario.camera, view.scenario.robot);
  const auto search = localize::SearchPredicted(view.frame.image, view.detector, localizer,
                                                view.pose, view.detection);
  EXPECT_EQ(search.looked_for, 1);
  EXPECT_TRUE(search.found.empty());
  ASSERT_EQ(search.rejected.size(), 1u);
  EXPECT_STREQ(search.rejected[0].reason, "predicted: dot too faint");
}

// The map's landmark has a dot the ceiling's lacks (another ID one bit away installed):
// it is not read as the map's.
TEST(PredictedSearch, AMapLandmarkWithADotTheCeilingLacksIsNotFound) {
  TrueView view;
  const sim::LandmarkTruth& truth = view.Widest();
  view.Forget(truth.id);
  LandmarkMap map = view.scenario.scene.map;
  MapLandmark* entry = nullptr;
  for (MapLandmark& l : map.landmarks)
    if (l.id == truth.id) entry = &l;
  ASSERT_NE(entry, nullptr);
  int more = 0;
  for (int k = 0; k < kCellCount && !more; ++k) {
    const int with_dot = entry->id | (1 << k);
    if (with_dot != entry->id && IsValidId(with_dot) && !map.Find(with_dot)) more = with_dot;
  }
  ASSERT_NE(more, 0);
  entry->id = more;
  const localize::Localizer localizer(map, view.scenario.camera, view.scenario.robot);
  const auto search = localize::SearchPredicted(view.frame.image, view.detector, localizer,
                                                view.pose, view.detection);
  EXPECT_TRUE(search.found.empty());
  ASSERT_EQ(search.rejected.size(), 1u);
  EXPECT_STREQ(search.rejected[0].reason, "predicted: dot too faint");
}

TEST(PredictedSearch, BadInputIsNamed) {
  TrueView view;
  detect::PredictedLandmark predicted;
  predicted.id = 12;  // a corner bit: no valid ID
  for (int k = 0; k < kCellCount; ++k)
    predicted.cell_px[k] = Eigen::Vector2d(300 + 8 * (k % 4), 200 + 8 * (k / 4));
  EXPECT_STREQ(view.detector.CheckPredicted(view.frame.image, predicted, 2.0).reason,
               "predicted: not a valid ID");
  const cv::Mat colour(view.frame.image.size(), CV_8UC3, cv::Scalar::all(0));
  predicted.id = 16;
  EXPECT_THROW(view.detector.CheckPredicted(colour, predicted, 2.0), InputError);
  // Cells beyond the image.
  for (auto& c : predicted.cell_px) c.x() += 1000;
  EXPECT_STREQ(view.detector.CheckPredicted(view.frame.image, predicted, 2.0).reason,
               "predicted: partly outside the image");
  localize::PredictedSearchOptions search;
  search.min_landmarks = 0;
  const localize::Localizer localizer = test::ScenarioLocalizer(view.scenario);
  EXPECT_THROW(localize::LocalizeFrame(view.frame.image, view.detector, localizer, 0, search),
               InputError);
  detect::DetectorOptions options;
  options.predicted.min_landmark_sigma = 1.0;  // below min_dot_sigma
  try {
    detect::Detector bad(options);
    ADD_FAILURE() << "options accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("predicted"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace zenith
