// zenith calibrate: camera intrinsics from images of a chessboard or circle grid.
#include <iostream>

#include "cli.hpp"
#include "commands.hpp"
#include "json.hpp"
#include "zenith/calib/calibration.hpp"
#include "zenith/camera/image_file_source.hpp"
#include "zenith/io/error.hpp"

namespace zenith::cli {

namespace {

int RunCalibrate(const ParsedArgs& args) {
  calib::Board board;
  const auto pattern = calib::ParsePattern(args.Get("pattern"));
  if (!pattern) throw UsageError(std::string("--pattern: expected ") + calib::kPatternNames);
  board.pattern = *pattern;
  board.rows = static_cast<int>(args.GetInt("rows", 0));
  board.cols = static_cast<int>(args.GetInt("cols", 0));
  board.square_m = args.GetDouble("square-m", 0.0);
  std::string why;
  if (!board.IsValid(&why)) throw UsageError(why);
  calib::CalibrationOptions options;
  options.fix_aspect_ratio = args.Has("fix-aspect");
  options.estimate_k3 = args.Has("k3");
  options.rational = args.Has("rational");
  options.estimate_skew = args.Has("skew");
  options.huber_px = args.GetDouble("huber-px", 0.0);
  options.outlier_rms_factor = args.GetDouble("reject-outliers", 0.0);
  if (!options.IsValid(&why)) throw UsageError(why);

  // The camera mode is the size of the images that show the pattern: an image without it
  // (of any size) is skipped, two sizes among the views are refused; a view where the
  // board has not moved adds nothing and is skipped.
  std::vector<calib::View> views;
  int width = 0, height = 0, unreadable = 0, without_pattern = 0, unmoved = 0;
  std::string first_view;
  for (const auto& path : args.positionals()) {
    cv::Mat image;
    try {
      image = camera::ReadGreyImage(path);
    } catch (const InputError& e) {
      std::cerr << e.what() << ", skipped\n";
      ++unreadable;
      continue;
    }
    if (image.depth() != CV_8U) image.convertTo(image, CV_8U, 255.0 / 65535.0);
    const auto points = calib::DetectPattern(image, board);
    if (!points) {
      std::cerr << path << ": pattern not found, skipped\n";
      ++without_pattern;
      continue;
    }
    if (views.empty()) {
      width = image.cols, height = image.rows, first_view = path;
    } else if (image.cols != width || image.rows != height) {
      throw InputError(path + ": " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                       ", but " + first_view + " is " + std::to_string(width) + "x" +
                       std::to_string(height) + " (all views must come from one camera mode)");
    }
    if (const auto same = calib::SameAsTakenView(*points, views, width, height)) {
      std::cerr << path << ": the board has not moved since " << views[*same].name << ", skipped\n";
      ++unmoved;
      continue;
    }
    std::cerr << path << ": " << points->size() << " points\n";
    views.push_back({path, *points});
  }
  if (views.empty())
    throw InputError("the pattern was found in none of the " +
                     std::to_string(args.positionals().size()) + " images (" +
                     std::to_string(unreadable) + " unreadable, " +
                     std::to_string(without_pattern) + " without the whole pattern)");
  const calib::CalibrationResult r = calib::Calibrate(board, views, width, height, options);
  std::cerr << r.summary.BriefReport() << "\n";

  CameraModel camera = r.camera;
  camera.name = args.GetOr("camera-name", "camera");
  calib::SaveCalibration(r, camera.name, args.Get("out"));

  json::Value parameters = json::Value::object();
  const auto add = [&](const char* name, double v) {
    json::Value p = {{"value", v}};
    if (r.std_dev.count(name)) p["std"] = r.std_dev.at(name);
    parameters[name] = p;
  };
  const auto& d = camera.distortion;
  add("fx", camera.fx_px);
  add("fy", camera.fy_px);
  add("cx", camera.cx_px);
  add("cy", camera.cy_px);
  add("skew", camera.skew_px);
  const char* const distortion_names[] = {"k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"};
  for (int i = 0; i < (options.rational ? 8 : 5); ++i) add(distortion_names[i], d[i]);
  json::Value views_json = json::Value::array();
  for (const auto& v : r.views)
    views_json.push_back({{"image", v.name}, {"rms_px", v.rms_px}, {"points", v.points}});
  std::cout << json::Line({{"calibration", args.Get("out")},
                           {"rms_px", r.summary.rms_px},
                           {"views_used", r.summary.views_used},
                           {"images", args.positionals().size()},
                           {"unreadable", unreadable},
                           {"without_pattern", without_pattern},
                           {"unmoved", unmoved},
                           {"parameters", parameters},
                           {"views", views_json},
                           {"iterations", r.summary.iterations},
                           {"initial_rms_px", r.summary.initial_rms_px},
                           {"outliers_removed", r.summary.outliers_removed},
                           {"termination", r.summary.termination},
                           {"time_s", r.summary.solve_seconds}})
            << "\n";
  return 0;
}

}  // namespace

std::vector<CommandSpec> CalibrateCommands() {
  return {
      {"calibrate",
       "camera intrinsics and distortion from images of a calibration target",
       "IMAGE...",
       true,
       {{"pattern", "KIND", "chessboard, circles (symmetric grid) or acircles (asymmetric grid)",
         true},
        {"rows", "R", "inner corners (chessboard) or circles along a column", true},
        {"cols", "C", "inner corners (chessboard) or circles along a row", true},
        {"square-m", "S", "corner or circle spacing in metres", true},
        {"out", "CALIB", "ROS camera_info YAML to write (atomically)", true},
        {"fix-aspect", "", "square pixels: fx = fy"},
        {"k3", "", "estimate the sixth-order radial term"},
        {"rational", "", "rational_polynomial model (k1..k6)"},
        {"skew", "", "estimate skew"},
        {"huber-px", "PX", "robust Huber loss with this scale"},
        {"reject-outliers", "K", "drop corners beyond K times the RMS and solve again"},
        {"camera-name", "NAME", "camera_name in the file (default camera)"}},
       "Zhang's closed form, then Levenberg-Marquardt over all views (Ceres). Prints a JSON\n"
       "summary (RMS, per-view errors, parameters with standard deviations); progress on stderr.",
       RunCalibrate}};
}

}  // namespace zenith::cli
