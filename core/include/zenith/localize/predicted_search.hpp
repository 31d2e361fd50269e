// The localizer's second pass over a frame. The pose from the landmarks that detection
// found puts the map's other landmarks in the image; each one wholly in view that was
// not found is looked for at the cells the pose predicts for it (the detector's stage
// 12: photometry at the cells, the map's pattern, no blob needed), and the pose is
// fitted again with those found. This reaches landmarks that one frame alone leaves
// below its level (faint dots in a wide lens's corners) or that a speck beside the grid
// made ambiguous, without any prior from earlier frames.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "zenith/detect/detector.hpp"
#include "zenith/localize/localizer.hpp"
#include "zenith/localize/robot_pose.hpp"

namespace zenith::localize {

struct PredictedSearchOptions {
  bool enabled = true;
  // Only from a pose fitted to at least this many landmarks: one landmark leaves the
  // tilt to a guess, and 3 degrees of tilt move a wide lens's corner landmark by 20 px.
  int min_landmarks = 2;

  bool IsValid(std::string* why) const;
};

struct PredictedSearch {
  std::vector<detect::Detection> found;
  std::vector<detect::DetectionResult::Rejection> rejected;  // looked for, not there: why
  int looked_for = 0;
};

// The landmarks of the localizer's map that `pose` puts wholly in the image (with room
// for their windows) and that `detection` holds no landmark near (within two pitches),
// checked by `detector` at their predicted cells; where it holds an unknown ID, the map's
// landmark is looked for all the same. The detector
// must see the image as the localizer's camera model does (the same calibration).
PredictedSearch SearchPredicted(const cv::Mat& image, const detect::Detector& detector,
                                const Localizer& localizer, const RobotPose& pose,
                                const detect::DetectionResult& detection);

// One frame through the whole pipeline: Detect, Locate, then (when enabled and the pose
// rests on min_landmarks or more) the predicted search and Locate again with what it
// found. Throws InputError for options that are not valid, and as Detect does.
struct FrameLocalization {
  // The predicted search's finds appended to landmarks, the unknown IDs read where they
  // are found taken out (misreadings of them), and the landmarks it looked for and did
  // not find appended to rejected (their reasons start "predicted: ").
  detect::DetectionResult detection;
  std::optional<RobotPose> pose;
  int predicted_landmarks = 0;  // the last ones of detection.landmarks
};
FrameLocalization LocalizeFrame(const cv::Mat& image, const detect::Detector& detector,
                                const Localizer& localizer, std::int64_t time_ns,
                                const PredictedSearchOptions& options = {},
                                const std::optional<Eigen::Vector3d>& gravity_base = std::nullopt,
                                LocateSummary* summary = nullptr);

}  // namespace zenith::localize
