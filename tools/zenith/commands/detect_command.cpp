// zenith detect: landmarks in images, as JSON Lines (FORMATS.md).
#include <chrono>
#include <iostream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include "cli.hpp"
#include "commands.hpp"
#include "json.hpp"
#include "zenith/camera/image_file_source.hpp"
#include "zenith/detect/debug_overlay.hpp"
#include "zenith/detect/detector.hpp"
#include "zenith/io/error.hpp"
#include "zenith/io/files.hpp"

namespace zenith::cli {

json::Value DetectionJson(const detect::Detection& d) {
  json::Value dots = json::Value::array(), cells = json::Value::array();
  for (const auto& dot : d.dots) {
    dots.push_back(json::Point(dot.center_px));
    cells.push_back(dot.cell);
  }
  return {{"id", d.id},
          {"center_px", json::Point(d.center_px)},
          {"yaw_image_rad", d.yaw_image_rad},
          {"dots_px", dots},
          {"dot_cells", cells},
          {"pitch_px", d.pitch_px},
          {"type", d.type}};
}

json::Value DetectionsJson(const std::vector<detect::Detection>& detections) {
  json::Value out = json::Value::array();
  for (const auto& d : detections) out.push_back(DetectionJson(d));
  return out;
}

LandmarkType LandmarkTypeFromArgs(const ParsedArgs& args, const LandmarkMap* map) {
  const std::string name = args.GetOr("type", "default");
  if (map) {
    const LandmarkType* type = map->FindType(name);
    if (!type) throw InputError(args.Get("map") + ": no landmark type '" + name + "'");
    return *type;
  }
  const auto type = BuiltInLandmarkType(name);
  if (!type)
    throw UsageError("--type " + name + ": without --map only 'default' and 'led08' are known");
  return *type;
}

detect::Detector MakeDetector(const ParsedArgs& args, std::optional<LandmarkMap> map,
                              std::optional<CameraModel> camera) {
  detect::Detector detector;
  detector.SetDefaultType(args.GetOr("type", "default"),
                          LandmarkTypeFromArgs(args, map ? &*map : nullptr));
  detector.SetMap(std::move(map));
  detector.SetCamera(std::move(camera));
  return detector;
}

detect::Detector MakeDetectorFromArgs(const ParsedArgs& args) {
  std::optional<LandmarkMap> map;
  if (const auto path = args.GetOptional("map")) map = LoadLandmarkMap(*path);
  std::optional<CameraModel> camera;
  if (const auto calib = args.GetOptional("calib")) camera = LoadCameraInfo(*calib);
  return MakeDetector(args, std::move(map), std::move(camera));
}

namespace {

int RunDetect(const ParsedArgs& args) {
  const detect::Detector detector = MakeDetectorFromArgs(args);
  const bool as_json = args.Has("json");
  int failures = 0;
  for (const auto& path : args.positionals()) {
    std::ostringstream line;
    try {
      const cv::Mat image = camera::ReadGreyImage(path);
      const auto start = std::chrono::steady_clock::now();
      const detect::DetectionResult result = detector.Detect(image);
      const auto time_us = std::chrono::duration_cast<std::chrono::microseconds>(
                               std::chrono::steady_clock::now() - start)
                               .count();
      if (as_json) {
        line << json::Line({{"image", path},
                            {"landmarks", DetectionsJson(result.landmarks)},
                            {"unknown", DetectionsJson(result.unknown)},
                            {"pose", nullptr},
                            {"time_us", time_us}});
      } else {
        line << path << ": " << result.landmarks.size() << " landmark(s)";
        for (const auto& d : result.landmarks) {
          line << "  id " << d.id << " at ("
               << FormatDouble(std::round(d.center_px.x() * 100) / 100) << ", "
               << FormatDouble(std::round(d.center_px.y() * 100) / 100) << ") yaw "
               << FormatDouble(std::round(d.yaw_image_rad * 180 / M_PI * 100) / 100) << " deg";
        }
        if (!result.unknown.empty()) line << "; " << result.unknown.size() << " unknown ID(s)";
        line << " [" << time_us << " us]";
      }
      std::cout << line.str() << "\n";
      if (const auto out = args.GetOptional("debug-image")) {
        // One image: that file; several: IMAGE's name inserted before the extension.
        std::string target = *out;
        if (args.positionals().size() > 1) {
          const auto slash = path.find_last_of('/');
          const std::string stem = path.substr(slash == std::string::npos ? 0 : slash + 1);
          const auto dot = target.find_last_of('.');
          target = dot == std::string::npos
                       ? target + "_" + stem
                       : target.substr(0, dot) + "_" + stem.substr(0, stem.find_last_of('.')) +
                             target.substr(dot);
        }
        std::vector<unsigned char> bytes;
        const auto dot = target.find_last_of('.');
        if (dot == std::string::npos ||
            !cv::imencode(target.substr(dot), detect::DrawDebugOverlay(image, result), bytes))
          throw UsageError("--debug-image " + target + ": cannot encode (use .png or .jpg)");
        WriteFileAtomic(target, std::string(bytes.begin(), bytes.end()));
      }
      if (args.Has("verbose")) {
        std::cerr << path << ": threshold " << result.threshold.level_dn << " DN (background "
                  << result.threshold.background_dn << ", noise " << result.threshold.noise_dn
                  << "), " << result.blob_count << " blobs, " << result.dot_count << " dot-like, "
                  << result.group_count << " groups, " << result.reference_triples
                  << " reference triples, " << result.second_look_landmarks
                  << " landmarks found by the second look\n";
        if (result.triples_over_budget > 0)
          std::cerr << "  " << result.triples_over_budget
                    << " reference triples over the search budget were not fitted\n";
        for (const auto& r : result.rejected) {
          std::cerr << "  rejected candidate at (" << r.center_px.x() << ", " << r.center_px.y()
                    << "): " << r.reason << "\n";
        }
      }
    } catch (const InputError& e) {
      ++failures;
      std::cerr << "zenith detect: " << e.what() << "\n";
      if (as_json) std::cout << json::Line({{"image", path}, {"error", e.what()}}) << "\n";
    }
  }
  std::cout.flush();
  if (failures)
    throw InputError(std::to_string(failures) + " of " + std::to_string(args.positionals().size()) +
                     " images could not be processed");
  return 0;
}

}  // namespace

std::vector<CommandSpec> DetectCommands() {
  return {
      {"detect",
       "find and decode landmarks in images",
       "IMAGE...",
       true,
       {{"map", "MAP", "landmark map: only its IDs are landmarks, others are reported as unknown"},
        {"calib", "CALIB", "ROS camera_info YAML: undistort before fitting grids"},
        {"type", "NAME", "landmark type to decode with (default: default)"},
        {"json", "", "JSON Lines on stdout, one object per image"},
        {"verbose", "", "explain on stderr: threshold, blob counts, rejected candidates"},
        {"debug-image", "OUT.png",
         "draw blobs, accepted landmarks and rejected candidates (with reasons) over the image; "
         "with several images, each one's name is added to OUT"}},
       "Images: PNG, JPEG, PGM, TIFF; 8 or 16 bit; grey or colour. An image that cannot be\n"
       "read is reported (and in --json gets an \"error\" object); the others are still processed.",
       RunDetect}};
}

}  // namespace zenith::cli
