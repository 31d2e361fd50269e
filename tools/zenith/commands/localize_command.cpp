// zenith localize: the robot pose in the map frame from each image (FORMATS.md).
#include <chrono>
#include <iostream>
#include <sstream>

#include "cli.hpp"
#include "commands.hpp"
#include "json.hpp"
#include "zenith/camera/image_file_source.hpp"
#include "zenith/io/error.hpp"
#include "zenith/localize/localizer.hpp"

namespace zenith::cli {

namespace {

int RunLocalize(const ParsedArgs& args) {
  const LandmarkMap map = LoadLandmarkMap(args.Get("map"));
  const CameraModel camera = LoadCameraInfo(args.Get("calib"));
  const detect::Detector detector = MakeDetector(args, map, camera);
  const RobotConfig robot = LoadRobotConfigOrDefault(args.GetOr("robot", ""));
  const localize::Localizer localizer(map, camera, robot);
  int failures = 0;
  for (const auto& path : args.positionals()) {
    try {
      const cv::Mat image = camera::ReadGreyImage(path);
      const auto start = std::chrono::steady_clock::now();
      const detect::DetectionResult result = detector.Detect(image);
      const auto pose = localizer.Locate(result.landmarks, 0);
      const auto time_us = std::chrono::duration_cast<std::chrono::microseconds>(
                               std::chrono::steady_clock::now() - start)
                               .count();
      std::ostringstream line;
      line << "{\"image\": " << json::Quote(path) << ", \"landmarks\": [";
      for (std::size_t i = 0; i < result.landmarks.size(); ++i) {
        line << (i ? ", " : "") << DetectionJson(result.landmarks[i]);
      }
      line << "], \"pose\": ";
      if (!pose) {
        line << "null";
      } else {
        line << "{\"x\": " << json::Number(pose->x_m) << ", \"y\": " << json::Number(pose->y_m)
             << ", \"yaw\": " << json::Number(pose->yaw_rad) << ", \"covariance\": [";
        for (int k = 0; k < 9; ++k)
          line << (k ? ", " : "") << json::Number(pose->covariance(k / 3, k % 3));
        line << "], \"landmarks_used\": [";
        for (std::size_t i = 0; i < pose->landmarks_used.size(); ++i)
          line << (i ? ", " : "") << pose->landmarks_used[i];
        line << "], \"landmarks_rejected\": [";
        for (std::size_t i = 0; i < pose->landmarks_rejected.size(); ++i) {
          line << (i ? ", " : "") << pose->landmarks_rejected[i];
        }
        line << "], \"roll\": " << json::Number(pose->roll_rad)
             << ", \"pitch\": " << json::Number(pose->pitch_rad)
             << ", \"tilt_estimated\": " << (pose->tilt_estimated ? "true" : "false")
             << ", \"rms_px\": " << json::Number(pose->rms_px) << "}";
      }
      line << ", \"time_us\": " << time_us << "}";
      std::cout << line.str() << "\n";
    } catch (const InputError& e) {
      ++failures;
      std::cerr << "zenith localize: " << e.what() << "\n";
      std::cout << "{\"image\": " << json::Quote(path) << ", \"error\": " << json::Quote(e.what())
                << "}\n";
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
        {"json", "",
         "JSON Lines on stdout (the only output format; accepted for symmetry with detect)"}},
       "Prints one JSON object per image: the landmarks, and the pose (x, y, yaw in the map frame, "
       "a\n"
       "3x3 covariance over them, the landmarks used), or \"pose\": null when no map landmark is "
       "seen.",
       RunLocalize}};
}

}  // namespace zenith::cli
