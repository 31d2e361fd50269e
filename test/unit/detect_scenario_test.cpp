// The scenario matrix: whole frames of every named simulator scenario (glows, wide-angle
// lenses, the illuminator's fall-off, dim LEDs, JPEG, motion blur, lamps, sunlight,
// specks), read as a user would: through the localizer (LocalizeFrame: detection, the
// pose, the predicted search) and by the detector alone with the map, with and without
// the calibration; recall asserted per scenario against named tolerances, with 0 wrong
// IDs and 0 false landmarks everywhere.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <string>
#include <utility>

#include "support/scenario_reading.hpp"
#include "zenith/detect/detector.hpp"
#include "zenith/localize/localizer.hpp"
#include "zenith/localize/predicted_search.hpp"
#include "zenith/sim/scenario.hpp"

namespace zenith {
namespace {

// Figures from the detection issue: over fully visible landmarks of pitch >= 4 px, the
// whole image, corners included.
constexpr double kLevelCleanRecall = 0.995;
constexpr double kClutterRecall = 0.98;     // lamps, sunlight, glows, specks
constexpr double kJpegMotionRecall = 0.95;  // JPEG q70, motion blur
constexpr double kMinPitchPx = 4.0;

struct Score {
  // wrong_ids: landmarks reported with another ID than the one there; misdecoded: IDs
  // decoded at a landmark that the map does not hold (reported as unknown, harmless to
  // localization, a miss all the same).
  int counted = 0, found = 0, wrong_ids = 0, misdecoded = 0, false_landmarks = 0;
  std::map<std::string, int> miss_reasons;
  double recall() const { return counted ? static_cast<double>(found) / counted : 1.0; }
};

// How the frames are read: by the detector alone, without or with the camera's
// calibration, or through the localizer's whole pipeline (LocalizeFrame: the detector
// with the calibration, the pose, then the predicted search where the pose puts the
// landmarks not found). Every frame on its own: no prior from earlier frames.
enum class Reading { kUncalibrated, kCalibrated, kLocalized };
const char* ToString(Reading r) {
  return r == Reading::kUncalibrated ? "uncalibrated"
         : r == Reading::kCalibrated ? "calibrated"
                                     : "localized";
}

// Reads every frame of the scenario and scores it against the ground truth.
Score Evaluate(const sim::Scenario& scenario, Reading reading) {
  const detect::Detector detector =
      test::ScenarioDetector(scenario, reading != Reading::kUncalibrated);
  const localize::Localizer localizer = test::ScenarioLocalizer(scenario);
  Score score;
  for (const auto& f : scenario.frames) {
    const sim::RenderedFrame frame =
        sim::Render(scenario.scene, scenario.camera, f.T_world_camera, f.render);
    localize::FrameLocalization read;
    if (reading == Reading::kLocalized) {
      read = localize::LocalizeFrame(frame.image, detector, localizer, 0);
    } else {
      read.detection = detector.Detect(frame.image);
    }
    const detect::DetectionResult& result = read.detection;
    const std::vector<detect::DetectionResult::Rejection>& rejected = result.rejected;
    const auto near = [](const Eigen::Vector2d& a, const sim::LandmarkTruth& t, double pitches) {
      return (a - t.center_px).norm() <= pitches * std::max(t.pitch_px, 2.0);
    };
    for (const auto& truth : frame.landmarks) {
      if (!truth.fully_visible || truth.pitch_px < kMinPitchPx) continue;
      ++score.counted;
      bool found = false;
      for (const auto& d : result.landmarks)
        found = found || (d.id == truth.id && near(d.center_px, truth, 1.0));
      score.found += found;
      if (found) continue;
      const char* reason = "no candidate";
      double best = 1e9;
      for (const auto& r : rejected) {
        const double distance = (r.center_px - truth.center_px).norm();
        if (distance < 3.0 * truth.pitch_px && distance < best) {
          best = distance;
          reason = r.reason;
        }
      }
      ++score.miss_reasons[reason];
    }
    for (const auto* list : {&result.landmarks, &result.unknown}) {
      for (const auto& d : *list) {
        bool near_any = false, wrong = false;
        for (const auto& truth : frame.landmarks) {
          if (!near(d.center_px, truth, 2.0)) continue;
          near_any = true;
          wrong = wrong || (d.id != truth.id && near(d.center_px, truth, 1.0));
        }
        (list == &result.landmarks ? score.wrong_ids : score.misdecoded) += wrong;
        score.false_landmarks += list == &result.landmarks && !near_any;
      }
    }
  }
  return score;
}

// Per scenario, the recall asserted through the localizer, and by the detector alone
// with and without the calibration. Through the localizer every scenario meets the
// issue's figure for its kind (clean ceilings including wide lenses, clutter, JPEG and
// motion). For the detector alone, where the figure is met it is asserted; where it is
// not yet met, the recall measured when the scenario was added (less one point) is
// asserted as a floor, so that a change can only move it up. Without the calibration a
// wide-angle lens compresses corner landmarks unevenly: past min_axis_ratio (0.8) they
// are found where the map confirms the ID, down to min_axis_ratio_known_id (0.65); the
// strongest lenses' corners go further.
struct Expected {
  const char* name;
  double localized, calibrated, uncalibrated;
};
constexpr Expected kExpected[] = {
    {"level_clean", kLevelCleanRecall, kLevelCleanRecall, kLevelCleanRecall},
    {"tilt_3deg", kLevelCleanRecall, kLevelCleanRecall, kLevelCleanRecall},
    {"wide_lens", kLevelCleanRecall, kClutterRecall, kClutterRecall},
    {"wide_lens_strong", kLevelCleanRecall, kClutterRecall, kClutterRecall},
    // The detector alone, not yet (measured 0.9900 / 0.9758).
    {"rational_110", kLevelCleanRecall, 0.98, 0.965},
    {"illuminator_falloff", kLevelCleanRecall, kLevelCleanRecall, kLevelCleanRecall},
    {"glow", kClutterRecall, kClutterRecall, kClutterRecall},
    {"lamps_sun_specks", kClutterRecall, kClutterRecall, kClutterRecall},
    // The detector alone, not yet (measured 0.9726 / 0.9485).
    {"clutter_glow", kClutterRecall, 0.965, 0.94},
    {"dim_leds", kClutterRecall, kClutterRecall, kClutterRecall},
    {"dim_leds_jpeg", kJpegMotionRecall, kJpegMotionRecall, kJpegMotionRecall},
    {"jpeg_q70", kJpegMotionRecall, kJpegMotionRecall, kJpegMotionRecall},
    {"jpeg_q95", kClutterRecall, kClutterRecall, kClutterRecall},
    {"motion_blur", kJpegMotionRecall, kJpegMotionRecall, kJpegMotionRecall},
    {"jpeg_motion", kJpegMotionRecall, kJpegMotionRecall, kJpegMotionRecall},
};

const Expected& ExpectedFor(const std::string& name) {
  for (const Expected& e : kExpected)
    if (name == e.name) return e;
  ADD_FAILURE() << "no expected recall for scenario " << name;
  return kExpected[0];
}

class ScenarioMatrix : public testing::TestWithParam<std::string> {};

TEST_P(ScenarioMatrix, RecallWrongIdsAndFalseLandmarks) {
  const std::string name = GetParam();
  const Expected& expected = ExpectedFor(name);
  const sim::Scenario scenario = sim::MakeScenario(name, 40, 7);
  for (Reading reading : {Reading::kLocalized, Reading::kCalibrated, Reading::kUncalibrated}) {
    const Score s = Evaluate(scenario, reading);
    std::string reasons;
    for (const auto& [reason, count] : s.miss_reasons)
      reasons += " [" + reason + ": " + std::to_string(count) + "]";
    std::printf("%-20s %-12s recall %.4f (%d/%d) wrong %d misdecoded %d false %d%s\n", name.c_str(),
                ToString(reading), s.recall(), s.found, s.counted, s.wrong_ids, s.misdecoded,
                s.false_landmarks, reasons.c_str());
    ASSERT_GT(s.counted, 200) << name;
    EXPECT_GE(s.recall(), reading == Reading::kLocalized    ? expected.localized
                          : reading == Reading::kCalibrated ? expected.calibrated
                                                            : expected.uncalibrated)
        << name << " " << ToString(reading);
    EXPECT_EQ(s.wrong_ids, 0) << name;
    EXPECT_EQ(s.false_landmarks, 0) << name;
  }
}

// Frame `index` of the scenario (`seed`), detected with its map and without its
// calibration.
std::pair<sim::RenderedFrame, detect::DetectionResult> DetectWithoutCalibration(
    const std::string& name, int index, std::uint64_t seed) {
  const sim::Scenario scenario = sim::MakeScenario(name, index + 1, seed);
  const auto& f = scenario.frames[index];
  sim::RenderedFrame frame =
      sim::Render(scenario.scene, scenario.camera, f.T_world_camera, f.render);
  detect::DetectionResult result = test::ScenarioDetector(scenario, false).Detect(frame.image);
  return {std::move(frame), std::move(result)};
}

// Found beyond the matrix's 40 frames (frame 61 of clutter_glow, seed 7, without the
// calibration): a speck and three dots of a landmark the detector missed read as ID 128
// (three references and one data dot, a landmark of the map) with no allowance, while
// the landmark's own candidate needed one. Two readings of the same dots that span alike
// are ambiguous unless one needs fewer allowances and holds as many dots: the 4-dot
// reading must not win.
TEST(SharedDots, AFewDotReadingDoesNotBeatALandmarkForNeedingFewerAllowances) {
  const auto [frame, result] = DetectWithoutCalibration("clutter_glow", 61, 7);
  EXPECT_FALSE(result.landmarks.empty());
  for (const auto& d : result.landmarks) {
    bool near_a_landmark = false;
    for (const auto& truth : frame.landmarks)
      near_a_landmark = near_a_landmark || (d.center_px - truth.center_px).norm() <=
                                               2.0 * std::max(truth.pitch_px, 2.0);
    EXPECT_TRUE(near_a_landmark) << "false landmark " << d.id << " at " << d.center_px.transpose();
  }
}

// Found in clutter_glow (frame 10, seed 7, without the calibration): a dot merged with a
// speck beside it, its blob pulled 0.47 pitch off the cell (2,2), in a corner compressed
// to an axis ratio of 0.74. The cell measures lit, and the speck leaves it uncertain for
// the map to read; the reading as measured is the map's, which costs no allowance, so the
// compression is the only other one and the landmark is found.
TEST(SpeckBesideACell, TheReadingAsMeasuredNeedsNoAllowance) {
  const auto [frame, result] = DetectWithoutCalibration("clutter_glow", 10, 7);
  const sim::LandmarkTruth* truth = nullptr;
  for (const auto& t : frame.landmarks)
    if (t.id == 3760) truth = &t;
  ASSERT_NE(truth, nullptr);
  bool found = false;
  for (const auto& d : result.landmarks)
    found =
        found || (d.id == truth->id && (d.center_px - truth->center_px).norm() < truth->pitch_px);
  EXPECT_TRUE(found);
}

INSTANTIATE_TEST_SUITE_P(Scenarios, ScenarioMatrix, testing::ValuesIn(sim::ScenarioNames()),
                         [](const testing::TestParamInfo<std::string>& info) {
                           return info.param;
                         });

}  // namespace
}  // namespace zenith
