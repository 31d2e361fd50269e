// Calibration time next to cv::calibrateCamera on the same corners (OpenCV's sample
// chessboards, fixed aspect ratio and k3, as OpenCV's own stored result).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "zenith/calib/calibration.hpp"

namespace {

using namespace zenith;

const calib::Board kBoard{calib::Pattern::kChessboard, 6, 9, 0.025};

const std::vector<calib::View>& SampleViews() {
  static const std::vector<calib::View> views = [] {
    std::vector<calib::View> v;
    for (int i = 1; i <= 14; ++i) {
      char path[96];
      std::snprintf(path, sizeof path, "/usr/share/doc/opencv-doc/examples/data/left%02d.jpg", i);
      if (!std::filesystem::exists(path)) continue;
      if (auto corners = calib::DetectPattern(cv::imread(path, cv::IMREAD_GRAYSCALE), kBoard)) {
        v.push_back({path, *corners});
      }
    }
    return v;
  }();
  return views;
}

void ZenithCalibrate(benchmark::State& state) {
  calib::CalibrationOptions options;
  options.fix_aspect_ratio = true;
  options.estimate_k3 = true;
  options.compute_covariance = state.range(0) != 0;
  double rms = 0.0;
  for (auto _ : state)
    rms = calib::Calibrate(kBoard, SampleViews(), 640, 480, options).summary.rms_px;
  state.counters["rms_px"] = rms;
  state.counters["views"] = static_cast<double>(SampleViews().size());
}

void CvCalibrateCamera(benchmark::State& state) {
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image;
  for (const auto& v : SampleViews()) {
    object.emplace_back();
    for (const auto& X : kBoard.ObjectPoints()) object.back().emplace_back(X.x(), X.y(), 0.f);
    image.emplace_back();
    for (const auto& p : v.image_px)
      image.back().emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  }
  double rms = 0.0;
  for (auto _ : state) {
    cv::Mat K = cv::Mat::eye(3, 3, CV_64F), D;
    std::vector<cv::Mat> rvecs, tvecs;
    if (state.range(0) != 0) {  // with the standard deviations, as ours computes them
      cv::Mat std_intrinsics, std_extrinsics, per_view;
      rms =
          cv::calibrateCamera(object, image, cv::Size(640, 480), K, D, rvecs, tvecs, std_intrinsics,
                              std_extrinsics, per_view, cv::CALIB_FIX_ASPECT_RATIO);
    } else {
      rms = cv::calibrateCamera(object, image, cv::Size(640, 480), K, D, rvecs, tvecs,
                                cv::CALIB_FIX_ASPECT_RATIO);
    }
  }
  state.counters["rms_px"] = rms;
}

// Argument: 1 with parameter standard deviations, 0 without.
BENCHMARK(ZenithCalibrate)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(CvCalibrateCamera)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
