// zenith localize: the robot pose in the map frame from each image (FORMATS.md).
#include <chrono>
#include <iostream>

#include "cli.hpp"
#include "commands.hpp"
#include "json.hpp"
#include "zenith/camera/image_file_source.hpp"
#include "zenith/io/error.hpp"
#include "zenith/localize/localizer.hpp"
#include "zenith/localize/predicted_search.hpp"

namespace zenith::cli {

namespace {

int RunLocalize(const ParsedArgs& args) {
  const LandmarkMap map = LoadLandmarkMap(args.Get("map"));
  const CameraModel camera = LoadCameraInfo(args.Get("calib"));
  const detect::Detector detector = MakeDetector(args, map, camera);
  const RobotConfig robot = LoadRobotConfigOrDefault(args.GetOr("robot", ""));
  const localize::Localizer localizer(map, camera, robot);
  localize::PredictedSearchOptions search;
  search.enabled = !args.Has("no-predicted-search");
  int failures = 0;
  for (const auto& path : args.positionals()) {
    try {
      const cv::Mat image = camera::ReadGreyImage(path);
      const auto start = std::chrono::steady_clock::now();
      const localize::FrameLocalization frame =
          localize::LocalizeFrame(image, detector, localizer, 0, search);
      const auto& pose = frame.pose;
      const auto time_us = std::chrono::duration_cast<std::chrono::microseconds>(
                               std::chrono::steady_clock::now() - start)
                               .count();
      json::Value pose_json = nullptr;
      if (pose) {
        json::Value covariance = json::Value::array();
        for (int k = 0; k < 9; ++k) covariance.push_back(pose->covariance(k / 3, k % 3));
        pose_json = {{"x", pose->x_m},
                     {"y", pose->y_m},
                     {"yaw", pose->yaw_rad},
                     {"covariance", covariance},
                     {"landmarks_used", pose->landmarks_used},
                     {"landmarks_rejected", pose->landmarks_rejected},
                     {"roll", pose->roll_rad},
                     {"pitch", pose->pitch_rad},
                     {"tilt_estimated", pose->tilt_estimated},
                     {"rms_px", pose->rms_px}};
      }
      const std::string line = json::Line({{"image", path},
                                           {"landmarks", DetectionsJson(frame.detection.landmarks)},
                                           {"predicted_landmarks", frame.predicted_landmarks},
                                           {"pose", pose_json},
                                           {"time_us", time_us}});
      std::cout << line << "\n";
    } catch (const InputError& e) {
      ++failures;
      std::cerr << "zenith localize: " << e.what() << "\n";
      std::cout << json::Line({{"image", path}, {"error", e.what()}}) << "\n";
    }
  }
  std::cout.flush();
  if (failures) {
    throw InputError(std::to_string(failures) + " of " + std::to_string(args.positionals().size()) +
                     " images could not be processed");
  }
  return 0;
}

}  // namespace

std::vector<CommandSpec> LocalizeCommands() {
  return {
      {"localize",
       "the robot pose on the map from each image",
       "IMAGE...",
       true,
       {{"map", "MAP", "landmark map", true},
        {"calib", "CALIB", "ROS camera_info YAML of the camera", true},
        {"robot", "ROBOT", "robot file with the camera mount (default: camera at the base origin)"},
        {"type", "NAME", "landmark type for IDs the map does not list (default: default)"},
        {"no-predicted-search", "",
         "use only the landmarks detection finds (default: also those the pose puts in view, "
         "checked at their predicted cells)"},
        {"json", "",
         "JSON Lines on stdout (the only output format; accepted for symmetry with detect)"}},
       "Prints one JSON object per image: the landmarks, and the pose (x, y, yaw in the map frame, "
       "a\n"
       "3x3 covariance over them, the landmarks used), or \"pose\": null when no map landmark is "
       "seen.\n"
       "Landmarks the pose from two or more of them puts in view, found at their predicted cells,\n"
       "are appended to \"landmarks\" (\"predicted_landmarks\" counts them) and the pose fitted "
       "again.",
       RunLocalize}};
}

}  // namespace zenith::cli
