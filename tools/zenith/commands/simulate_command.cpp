// zenith simulate: render what the ceiling camera would see, with ground truth.
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "cli.hpp"
#include "commands.hpp"
#include "json.hpp"
#include "zenith/geometry/robot_config.hpp"
#include "zenith/io/error.hpp"
#include "zenith/io/files.hpp"
#include "zenith/sim/renderer.hpp"
#include "zenith/sim/scenario.hpp"
#include "zenith/sim/trajectory.hpp"

namespace zenith::cli {

namespace {

std::vector<double> ParseList(const std::string& option, const std::string& text,
                              std::size_t count) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) values.push_back(ParseDouble(option, item));
  if (values.size() != count) {
    throw UsageError(option + ": expected " + std::to_string(count) +
                     " comma-separated numbers, got '" + text + "'");
  }
  return values;
}

// The truth of one frame as a JSON line.
std::string TruthLine(const std::string& image, const sim::RenderedFrame& frame,
                      const json::Value& robot) {
  json::Value landmarks = json::Value::array();
  for (const auto& l : frame.landmarks) {
    landmarks.push_back({{"id", l.id},
                         {"center_px", json::Point(l.center_px)},
                         {"yaw_image_rad", l.yaw_image_rad},
                         {"pitch_px", l.pitch_px},
                         {"fully_visible", l.fully_visible},
                         {"under_lamp", l.occluded}});
  }
  return json::Line({{"image", image}, {"robot", robot}, {"landmarks", landmarks}});
}

void WriteImage(const std::string& out, const cv::Mat& image) {
  std::vector<unsigned char> bytes;
  const auto dot = out.find_last_of('.');
  if (dot == std::string::npos || !cv::imencode(out.substr(dot), image, bytes)) {
    throw UsageError("cannot encode '" + out + "' (use .png, .pgm or .tiff)");
  }
  WriteFileAtomic(out, std::string(bytes.begin(), bytes.end()));
}

// --scenario NAME: the scenario's frames, its map and its camera into the folder.
int RunScenario(const ParsedArgs& args, const std::string& name) {
  const long long frames = args.GetInt("frames", 20);
  const sim::Scenario scenario = sim::MakeScenario(
      name, static_cast<int>(frames), static_cast<std::uint64_t>(args.GetInt("seed", 1)));
  const std::string dir = args.Get("out");
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) throw InputError(dir + ": cannot create the folder (" + error.message() + ")");
  SaveLandmarkMap(scenario.scene.map, dir + "/map.yaml");
  SaveCameraInfo(scenario.camera, dir + "/camera.yaml");
  std::string lines;
  for (std::size_t i = 0; i < scenario.frames.size(); ++i) {
    const auto& f = scenario.frames[i];
    const sim::RenderedFrame frame =
        sim::Render(scenario.scene, scenario.camera, f.T_world_camera, f.render);
    char file[32];
    std::snprintf(file, sizeof file, "/frame_%05zu.png", i);
    WriteImage(dir + file, frame.image);
    const Eigen::Vector3d t = f.T_world_camera.translation();
    lines += TruthLine(dir + file, frame,
                       {{"camera_x", t.x()}, {"camera_y", t.y()}, {"camera_z", t.z()}}) +
             "\n";
  }
  WriteFileAtomic(dir + "/truth.jsonl", lines);
  std::cerr << "scenario " << name << " (" << scenario.description << "): wrote " << frames
            << " frames, map.yaml, camera.yaml and truth.jsonl into " << dir << "\n";
  return 0;
}

int RunSimulate(const ParsedArgs& args) {
  if (args.Has("list-scenarios")) {
    for (const auto& name : sim::ScenarioNames())
      std::cout << name << "\t" << sim::ScenarioDescription(name) << "\n";
    return 0;
  }
  if (const auto name = args.GetOptional("scenario")) return RunScenario(args, *name);
  if (!args.Has("map")) throw UsageError("give --map MAP (or --scenario NAME)");
  sim::Scene scene;
  scene.map = LoadLandmarkMap(args.Get("map"));
  const CameraModel camera =
      args.Has("calib") ? LoadCameraInfo(args.Get("calib")) : sim::MakeDefaultSimCamera();
  const RobotConfig robot = LoadRobotConfigOrDefault(args.GetOr("robot", ""));
  const auto tilt = ParseList("--tilt-deg", args.GetOr("tilt-deg", "0,0"), 2);
  sim::RenderOptions options;
  options.read_noise_dn = args.GetDouble("noise-dn", options.read_noise_dn);
  options.blur_sigma_px = args.GetDouble("blur-px", options.blur_sigma_px);
  options.sun_patches = static_cast<int>(args.GetInt("sun", 0));
  options.specks = static_cast<int>(args.GetInt("specks", 0));
  options.seed = static_cast<std::uint64_t>(args.GetInt("seed", 1));
  options.bit_depth = static_cast<int>(args.GetInt("bit-depth", 8));
  if (args.Has("lamps")) sim::AddLampsBesideLandmarks(&scene);
  std::string why;
  if (!options.IsValid(&why)) throw UsageError(why);
  const auto render = [&](double x, double y, double yaw, std::uint64_t seed,
                          const std::string& out) {
    sim::RenderOptions frame_options = options;
    frame_options.seed = seed;
    const Eigen::Isometry3d T_world_base =
        MakeBasePose(x, y, yaw, tilt[0] * M_PI / 180, tilt[1] * M_PI / 180);
    const sim::RenderedFrame frame =
        sim::Render(scene, camera, T_world_base * robot.T_base_camera, frame_options);
    WriteImage(out, frame.image);
    return TruthLine(out, frame, {{"x", x}, {"y", y}, {"yaw", yaw}});
  };
  if (const auto kind = args.GetOptional("trajectory")) {
    std::vector<sim::TrajectoryPose> poses;
    if (*kind == "loop") {
      poses = sim::LoopTrajectory(sim::LoopOverMap(scene.map));
    } else if (*kind == "lawnmower") {
      poses = sim::LawnmowerTrajectory(sim::LawnmowerOverMap(scene.map));
    } else {
      throw UsageError("--trajectory: expected loop or lawnmower");
    }
    const long long frames = args.GetInt("frames", static_cast<long long>(poses.size()));
    const std::string dir = args.Get("out");
    std::string lines;
    for (long long i = 0; i < frames && i < static_cast<long long>(poses.size()); ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "/frame_%05lld.png", i);
      const auto& p = poses[i];
      lines += render(p.x_m, p.y_m, p.yaw_rad, options.seed + static_cast<std::uint64_t>(i),
                      dir + name) +
               "\n";
    }
    WriteFileAtomic(dir + "/truth.jsonl", lines);
    std::cerr << "wrote " << std::min<long long>(frames, static_cast<long long>(poses.size()))
              << " frames and " << dir << "/truth.jsonl\n";
    return 0;
  }
  if (!args.Has("pose")) throw UsageError("give --pose X,Y,YAW (or --trajectory loop|lawnmower)");
  const auto pose = ParseList("--pose", args.Get("pose"), 3);
  std::cout << render(pose[0], pose[1], pose[2], options.seed, args.Get("out")) << "\n";
  return 0;
}

}  // namespace

std::vector<CommandSpec> SimulateCommands() {
  return {
      {"simulate",
       "render a simulated ceiling camera image with ground truth",
       "",
       false,
       {{"map", "MAP", "landmark map to render"},
        {"scenario", "NAME",
         "render frames of a named scenario (with its map and camera) into --out"},
        {"list-scenarios", "", "list the named scenarios"},
        {"pose", "X,Y,YAW", "robot pose in the map frame (m, m, rad)"},
        {"out", "PATH", "output image (.png, .pgm, .tiff), or folder with --trajectory/--scenario"},
        {"trajectory", "KIND", "loop or lawnmower over the map's landmarks: a sequence of frames"},
        {"frames", "N", "with --trajectory: at most N frames; with --scenario: N (default 20)",
         false, 1, 100000},
        {"calib", "CALIB", "camera (default: 640x480, f = 400 px, no distortion)"},
        {"robot", "ROBOT", "robot file with the camera mount (default: camera at the base origin)"},
        {"tilt-deg", "ROLL,PITCH", "tilt of the robot base in degrees (default 0,0)"},
        {"noise-dn", "SIGMA", "read noise in DN (default 2)"},
        {"blur-px", "SIGMA", "optical blur in pixels (default 0.6)"},
        {"lamps", "", "add a fluorescent tube next to every landmark"},
        {"sun", "N", "sunlight patches"},
        {"specks", "N", "bright specks"},
        {"bit-depth", "B", "8, 10, 12 or 16 (default 8)"},
        {"seed", "S", "random seed (default 1)"}},
       "Prints the ground truth (robot pose, visible landmarks, their image centres and yaw) as "
       "one\n"
       "JSON line; with --trajectory, writes frame_NNNNN.png and truth.jsonl into the folder.",
       RunSimulate}};
}

}  // namespace zenith::cli
