// zenith map build | check | diff
#include <algorithm>
#include <iostream>
#include <set>
#include <sstream>

#include "cli.hpp"
#include "commands.hpp"
#include "json.hpp"
#include "zenith/camera/image_file_source.hpp"
#include "zenith/io/error.hpp"
#include "zenith/io/files.hpp"
#include "zenith/map/map_builder.hpp"

namespace zenith::cli {

namespace {

// --ids: a comma-separated list, or a file of IDs (separated by commas or white space,
// '#' starts a comment).
std::set<int> ParseInstalledIds(const std::string& value) {
  std::string text = value;
  const bool is_list = value.find_first_not_of("0123456789, ") == std::string::npos;
  if (!is_list) text = ReadFile(value);
  std::set<int> ids;
  std::istringstream lines(text);
  std::string line;
  int line_number = 0;
  while (std::getline(lines, line)) {
    ++line_number;
    line = line.substr(0, line.find('#'));
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream words(line);
    std::string word;
    while (words >> word) {
      const std::string where =
          is_list ? "--ids" : "--ids " + value + ":" + std::to_string(line_number);
      if (word.find_first_not_of("0123456789") != std::string::npos || word.size() > 5)
        throw UsageError(where + ": '" + word + "' is not a landmark ID");
      const int id = std::stoi(word);
      if (!IsValidId(id)) throw UsageError(where + ": " + word + " is not a valid landmark ID");
      ids.insert(id);
    }
  }
  if (ids.empty()) throw UsageError("--ids " + value + ": no IDs");
  return ids;
}

void PrintFindings(const std::vector<map::VettingFinding>& findings, std::ostream& out) {
  for (const auto& f : findings) {
    out << "  landmark " << f.id << ": " << map::ToString(f.rule) << ", " << f.reason
        << (f.excluded ? " (left out)" : "") << "\n";
  }
}

json::Value FindingsJson(const std::vector<map::VettingFinding>& findings) {
  json::Value out = json::Value::array();
  for (const auto& f : findings) {
    out.push_back({{"id", f.id},
                   {"rule", map::ToString(f.rule)},
                   {"other_id", f.other_id},
                   {"excluded", f.excluded},
                   {"reason", f.reason}});
  }
  return out;
}

map::VettingOptions VettingFromArgs(const ParsedArgs& args) {
  map::VettingOptions vetting;
  vetting.min_observations = static_cast<int>(args.GetInt("min-observations", 3));
  vetting.keep_height_outliers = args.Has("keep-height-outliers");
  std::string why;
  if (!vetting.IsValid(&why)) throw UsageError(why);
  return vetting;
}

int RunBuild(const ParsedArgs& args) {
  const CameraModel camera = LoadCameraInfo(args.Get("calib"));
  const RobotConfig robot = LoadRobotConfig(args.Get("robot"));
  const std::string out = args.Get("out");
  std::optional<LandmarkMap> existing;
  if (args.Has("update")) existing = LoadLandmarkMap(out);
  std::map<std::string, LandmarkType> types;
  if (existing) types = existing->landmark_types;
  const std::string type_name = args.GetOr("type", "default");
  if (!types.count(type_name)) {
    const auto builtin = BuiltInLandmarkType(type_name);
    if (!builtin)
      throw UsageError("--type " + type_name +
                       ": not a built-in type nor in the map being updated");
    types[type_name] = *builtin;
  }
  detect::Detector detector;  // mapping mode: every valid ID is a landmark
  detector.SetDefaultType(type_name, types.at(type_name));
  detector.SetCamera(camera);
  std::vector<map::FrameObservation> frames;
  for (const auto& path : args.positionals()) {
    try {
      const cv::Mat image = camera::ReadGreyImage(path);
      map::FrameObservation f;
      f.source = path;
      f.time_ns = static_cast<std::int64_t>(frames.size());
      f.landmarks = detector.Detect(image).landmarks;
      std::cerr << path << ": " << f.landmarks.size() << " landmark(s)\n";
      frames.push_back(std::move(f));
    } catch (const InputError& e) {
      std::cerr << e.what() << ", skipped\n";
    }
  }
  map::MapBuildOptions options;
  options.reference_id = static_cast<int>(args.GetInt("reference", 0));
  options.vetting = VettingFromArgs(args);
  options.level_floor = !args.Has("uneven-floor");
  options.max_iterations = static_cast<int>(args.GetInt("max-iterations", options.max_iterations));
  if (const auto ids = args.GetOptional("ids")) options.installed_ids = ParseInstalledIds(*ids);
  std::string why;
  if (!options.IsValid(&why)) throw UsageError(why);
  const map::MapBuildResult r =
      map::BuildMap(frames, camera, robot, types, options, existing ? &*existing : nullptr);
  const bool backup = SaveLandmarkMapKeepingBackup(r.optimized, out);
  std::cerr << r.summary.BriefReport() << "\n";
  PrintFindings(r.summary.findings, std::cerr);
  if (backup) std::cerr << "previous map kept as " << out << ".bak\n";
  std::cout << json::Line({{"map", out},
                           {"landmarks", r.summary.landmarks},
                           {"frames", r.summary.frames},
                           {"frames_used", r.summary.frames_used},
                           {"observations", r.summary.observations},
                           {"loop_closures", r.summary.loop_closures},
                           {"rms_px", r.summary.final_rms_px},
                           {"chained_rms_px", r.summary.initial_rms_px},
                           {"seen_once", r.summary.seen_once.size()},
                           {"not_installed", r.summary.not_installed},
                           {"iterations", r.summary.iterations},
                           {"converged", r.summary.converged},
                           {"findings", FindingsJson(r.summary.findings)},
                           {"time_s", r.summary.solve_seconds}})
            << "\n";
  return 0;
}

int RunCheck(const ParsedArgs& args) {
  const std::string path = args.positionals().at(0);
  const LandmarkMap map = LoadLandmarkMap(path);  // validates; throws with file:line and key
  int without_quality = 0, single = 0;
  double worst_std = 0.0;
  int worst_id = 0;
  for (const auto& l : map.landmarks) {
    if (!l.std_xy_m)
      ++without_quality;
    else if (*l.std_xy_m > worst_std)
      worst_std = *l.std_xy_m, worst_id = l.id;
    if (l.observations && *l.observations <= 1) ++single;
  }
  std::cout << path << ": valid, " << map.landmarks.size() << " landmarks, "
            << map.landmark_types.size() << " types, reference "
            << (map.reference_id ? std::to_string(*map.reference_id) : "none") << "\n";
  if (worst_id)
    std::cout << "  largest position std: " << worst_std * 1000 << " mm (landmark " << worst_id
              << ")\n";
  if (without_quality)
    std::cout << "  " << without_quality << " landmarks without standard deviations (not mapped)\n";
  if (single)
    std::cout << "  warning: " << single << " landmarks observed once: poorly constrained\n";
  // The map builder's vetting rules, on the map as it is (hand-made entries without
  // observation counts are taken as established).
  std::set<int> established;
  if (map.reference_id) established.insert(*map.reference_id);
  const auto findings = map::VetLandmarks(map, established, VettingFromArgs(args));
  if (!findings.empty()) {
    std::cout << "  " << findings.size() << " vetting findings (a map build would leave out "
              << map::ExcludedIds(findings).size() << " landmarks):\n";
    PrintFindings(findings, std::cout);
  }
  for (const auto& l : map.landmarks) {
    std::cout << "  " << l.id << "  x " << l.x_m << "  y " << l.y_m << "  z " << l.z_m << "  yaw "
              << l.yaw_rad;
    if (l.std_xy_m) std::cout << "  std_xy " << *l.std_xy_m * 1000 << " mm";
    if (l.observations) std::cout << "  seen " << *l.observations;
    std::cout << "\n";
  }
  return 0;
}

int RunDiff(const ParsedArgs& args) {
  if (args.positionals().size() != 2) throw UsageError("expected two maps: A B");
  const LandmarkMap a = LoadLandmarkMap(args.positionals()[0]),
                    b = LoadLandmarkMap(args.positionals()[1]);
  double worst = 0.0;
  for (const auto& d : map::DiffMaps(a, b)) {
    if (d.only_in_a || d.only_in_b) {
      std::cout << json::Line({{"id", d.id}, {"only_in", d.only_in_a ? "a" : "b"}}) << "\n";
      continue;
    }
    worst = std::max(worst, d.distance_m);
    std::cout << json::Line({{"id", d.id},
                             {"dx_m", d.dx_m},
                             {"dy_m", d.dy_m},
                             {"dz_m", d.dz_m},
                             {"dyaw_rad", d.dyaw_rad},
                             {"distance_m", d.distance_m}})
              << "\n";
  }
  std::cerr << "largest horizontal difference: " << worst * 1000 << " mm\n";
  return 0;
}

}  // namespace

std::vector<CommandSpec> MapCommands() {
  return {
      {"map build",
       "build (or with --update, extend) a landmark map from images",
       "IMAGE...",
       true,
       {{"calib", "CALIB", "ROS camera_info YAML of the camera", true},
        {"robot", "ROBOT", "robot file with the camera mount", true},
        {"out", "MAP", "map file to write (atomically)", true},
        {"reference", "ID", "landmark that fixes the world frame (default: the first one seen)"},
        {"type", "NAME", "landmark type of the installation (default: default)"},
        {"update", "", "start from the map in --out: refine it, add new landmarks, keep MAP.bak"},
        {"ids", "LIST|FILE",
         "the IDs installed (comma-separated, or a file of IDs): others are misreads, dropped"},
        {"min-observations", "N", "frames a landmark needs to enter the map (default 3)"},
        {"keep-height-outliers", "",
         "keep landmarks more than 25 % off their neighbours' height (reported either way)"},
        {"uneven-floor", "",
         "the camera was not carried level (ramps, several floor levels, by hand): frames are "
         "not held near a level floor"},
        {"max-iterations", "N",
         "optimisation iterations at most (default 50; a site of a thousand landmarks and more "
         "may need more: the summary says when it did not converge)",
         false, 1, 10000}},
       "Images in driving order. Every frame with a mapped landmark gives the camera pose; the "
       "pose\n"
       "gives the unknown landmarks in view (chaining); then every dot of every frame is "
       "optimised\n"
       "together. Prints a JSON summary; the previous map, if any, is kept as MAP.bak.",
       RunBuild},
      {"map check",
       "validate a map and report its quality and vetting findings",
       "MAP",
       true,
       {{"min-observations", "N", "frames a landmark needs (default 3)"},
        {"keep-height-outliers", "", "report height outliers without counting them as left out"}},
       "Lists, as map build would find them: landmarks whose grids overlap or that are one bit\n"
       "apart at one place (misread IDs), landmarks seen in too few frames, and landmarks far off\n"
       "their neighbours' height.",
       RunCheck},
      {"map diff",
       "per-landmark differences between two maps (JSON Lines, B - A)",
       "A B",
       true,
       {},
       "",
       RunDiff},
  };
}

}  // namespace zenith::cli
