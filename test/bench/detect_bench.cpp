// Detection speed next to baselines in the same process and run (ratios, not absolute
// times): a cv::threshold pass over the same frame, and the AprilTag 3 library and
// OpenCV's ArUco detector on their own markers at the same resolution. OpenCV runs on
// one thread, as the detector does, so the ratios compare equal work.
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "support/scenario_reading.hpp"
#include "zenith/detect/detector.hpp"
#include "zenith/geometry/robot_config.hpp"
#include "zenith/localize/localizer.hpp"
#include "zenith/localize/predicted_search.hpp"
#include "zenith/sim/renderer.hpp"
#include "zenith/sim/scenario.hpp"

namespace {

using namespace zenith;

// A ceiling with `landmarks` landmarks (on a grid) and lamps between them, seen level.
struct LandmarkCeiling {
  sim::Scene scene;
  CameraModel camera;
  cv::Mat image;
};
LandmarkCeiling MakeLandmarkCeiling(int width, int height, int landmarks) {
  const double focal = width * 0.625;  // 640 px -> f = 400 px
  LandmarkCeiling ceiling;
  sim::Scene& scene = ceiling.scene;
  const auto ids = SelectIds(std::max(landmarks, 1), 2, 2);
  const double height_m = 2.5, spacing_m = 0.55;
  const int columns = 5;
  for (int i = 0; i < landmarks; ++i) {
    MapLandmark l;
    l.id = ids[i];
    l.x_m = (i % columns - 2) * spacing_m;
    l.y_m = (i / columns - 0.5) * spacing_m * 1.2;
    l.z_m = height_m;
    l.yaw_rad = 0.3 * i;
    scene.map.landmarks.push_back(l);
  }
  for (int i = 0; i < 4; ++i) {
    sim::CeilingLamp lamp;
    lamp.shape = i % 2 ? sim::CeilingLamp::Shape::kDownlight : sim::CeilingLamp::Shape::kTube;
    lamp.center_world_m = {(i - 1.5) * 0.55 + 0.27, 0.75, height_m + 0.01};
    lamp.length_m = 0.4;
    scene.lamps.push_back(lamp);
  }
  sim::RenderOptions options;
  options.specks = 10;
  ceiling.camera = MakeIdealCamera(width, height, focal);
  ceiling.image = sim::Render(scene, ceiling.camera, Eigen::Isometry3d::Identity(), options).image;
  return ceiling;
}
cv::Mat LandmarkFrame(int width, int height, int landmarks) {
  return MakeLandmarkCeiling(width, height, landmarks).image;
}

// White-on-black is what the IR camera sees; the peers' markers are black-bordered on
// white, so they get their natural polarity: dark markers on a light frame.
cv::Mat AprilTagFrame(int width, int height, int tags) {
  cv::Mat frame(height, width, CV_8U, cv::Scalar(200));
  apriltag_family_t* family = tag36h11_create();
  const int side = width / 12;
  for (int i = 0; i < tags; ++i) {
    image_u8_t* tag = apriltag_to_image(family, i);
    cv::Mat tag_image(tag->height, tag->width, CV_8U, tag->buf, tag->stride), scaled;
    cv::resize(tag_image, scaled, cv::Size(side, side), 0, 0, cv::INTER_NEAREST);
    scaled.copyTo(
        frame(cv::Rect(side / 2 + (i % 5) * 2 * side, side + (i / 5) * 2 * side, side, side)));
    // image_u8_destroy is not exported by Debian's libapriltag; it frees these two.
    std::free(tag->buf);
    std::free(tag);
  }
  tag36h11_destroy(family);
  return frame;
}

cv::Mat ArucoFrame(int width, int height, int markers) {
  cv::Mat frame(height, width, CV_8U, cv::Scalar(200));
  const auto dictionary = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50);
  const int side = width / 12;
  for (int i = 0; i < markers; ++i) {
    cv::Mat marker;
    cv::aruco::drawMarker(dictionary, i, side, marker);
    marker.copyTo(
        frame(cv::Rect(side / 2 + (i % 5) * 2 * side, side + (i / 5) * 2 * side, side, side)));
  }
  return frame;
}

void ZenithDetect(benchmark::State& state) {
  const cv::Mat frame =
      LandmarkFrame(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
                    static_cast<int>(state.range(2)));
  const detect::Detector detector;
  detect::DetectionResult result;
  for (auto _ : state) {
    result = detector.Detect(frame);
    benchmark::DoNotOptimize(result.landmarks.data());
  }
  // What the frame costs: its blobs, dot-like blobs, reference triples and rejections.
  state.counters["found"] = static_cast<double>(result.landmarks.size());
  state.counters["blobs"] = result.blob_count;
  state.counters["dots"] = result.dot_count;
  state.counters["triples"] = result.reference_triples;
  state.counters["rejected"] = static_cast<double>(result.rejected.size());
}

void CvThreshold(benchmark::State& state) {
  const cv::Mat frame =
      LandmarkFrame(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
                    static_cast<int>(state.range(2)));
  cv::Mat binary;
  for (auto _ : state) {
    cv::threshold(frame, binary, 40, 255, cv::THRESH_BINARY);
    benchmark::DoNotOptimize(binary.data);
  }
}

void AprilTag3(benchmark::State& state) {
  const cv::Mat frame =
      AprilTagFrame(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
                    static_cast<int>(state.range(2)));
  apriltag_family_t* family = tag36h11_create();
  apriltag_detector_t* detector = apriltag_detector_create();
  apriltag_detector_add_family(detector, family);
  detector->nthreads = 1;
  image_u8_t image{frame.cols, frame.rows, static_cast<int32_t>(frame.step), frame.data};
  int found = 0;
  for (auto _ : state) {
    zarray_t* detections = apriltag_detector_detect(detector, &image);
    found = zarray_size(detections);
    apriltag_detections_destroy(detections);
  }
  state.counters["found"] = found;
  apriltag_detector_destroy(detector);
  tag36h11_destroy(family);
}

void ArucoDetect(benchmark::State& state) {
  const cv::Mat frame =
      ArucoFrame(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
                 static_cast<int>(state.range(2)));
  const auto dictionary = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50);
  const auto parameters = cv::aruco::DetectorParameters::create();
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  for (auto _ : state) {
    cv::aruco::detectMarkers(frame, dictionary, corners, ids, parameters);
    benchmark::DoNotOptimize(ids.data());
  }
  state.counters["found"] = static_cast<double>(ids.size());
}

// What the localizer component does per frame, without rendering or DDS: detection with
// the map (as the component runs it), then the pose (`locate`); next to the detection
// alone, on the same frames, so that the localizer's own share is their difference.
// detect_only: Detect; detect_and_locate: Detect and Locate; localize_frame: LocalizeFrame
// (the same, then the predicted search, which here finds every landmark detected and so
// only projects the map).
enum class FrameWork { kDetect, kLocate, kLocalizeFrame };
void ZenithLocalizeFrame(benchmark::State& state, FrameWork work) {
  const LandmarkCeiling ceiling =
      MakeLandmarkCeiling(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
                          static_cast<int>(state.range(2)));
  detect::Detector detector;
  detector.SetMap(ceiling.scene.map);
  detector.SetCamera(ceiling.camera);
  const localize::Localizer localizer(ceiling.scene.map, ceiling.camera, RobotConfig{});
  std::size_t landmarks = 0;
  for (auto _ : state) {
    if (work == FrameWork::kLocalizeFrame) {
      const auto read = localize::LocalizeFrame(ceiling.image, detector, localizer, 0);
      landmarks = read.pose ? read.pose->landmarks_used.size() : 0;
    } else {
      const auto detected = detector.Detect(ceiling.image).landmarks;
      landmarks = detected.size();
      if (work == FrameWork::kLocate) {
        const auto pose = localizer.Locate(detected, 0);
        landmarks = pose ? pose->landmarks_used.size() : 0;
      }
    }
    benchmark::DoNotOptimize(landmarks);
  }
  state.counters["landmarks"] = static_cast<double>(landmarks);
}
void LocalizeSizes(benchmark::internal::Benchmark* b) {
  for (auto [w, h] : {std::pair{640, 480}, std::pair{1280, 1024}}) {
    for (int n : {1, 10}) b->Args({w, h, n});
  }
  b->Unit(benchmark::kMicrosecond);
}
BENCHMARK_CAPTURE(ZenithLocalizeFrame, detect_only, FrameWork::kDetect)->Apply(LocalizeSizes);
BENCHMARK_CAPTURE(ZenithLocalizeFrame, detect_and_locate, FrameWork::kLocate)->Apply(LocalizeSizes);
BENCHMARK_CAPTURE(ZenithLocalizeFrame, localize_frame, FrameWork::kLocalizeFrame)
    ->Apply(LocalizeSizes);

// The predicted search where it works: 20 frames of rational_110 (a 110-degree lens, faint
// corners), each through LocalizeFrame with the search and without, a frame an iteration.
void ZenithPredictedSearch(benchmark::State& state, bool search) {
  const sim::Scenario scenario = sim::MakeScenario("rational_110", 20, 7);
  std::vector<cv::Mat> images;
  for (const auto& f : scenario.frames)
    images.push_back(
        sim::Render(scenario.scene, scenario.camera, f.T_world_camera, f.render).image);
  const detect::Detector detector = test::ScenarioDetector(scenario);
  const localize::Localizer localizer = test::ScenarioLocalizer(scenario);
  localize::PredictedSearchOptions options;
  options.enabled = search;
  std::size_t frame = 0, added = 0, frames = 0;
  for (auto _ : state) {
    const auto read =
        localize::LocalizeFrame(images[frame++ % images.size()], detector, localizer, 0, options);
    added += static_cast<std::size_t>(read.predicted_landmarks);
    ++frames;
  }
  state.counters["added_per_frame"] = static_cast<double>(added) / std::max<std::size_t>(1, frames);
}
BENCHMARK_CAPTURE(ZenithPredictedSearch, without, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(ZenithPredictedSearch, with, true)->Unit(benchmark::kMicrosecond);

void Sizes(benchmark::internal::Benchmark* b) {
  for (auto [w, h] : {std::pair{640, 480}, std::pair{1280, 1024}}) {
    for (int n : {0, 1, 10}) b->Args({w, h, n});
  }
  b->Unit(benchmark::kMicrosecond);
}

BENCHMARK(ZenithDetect)->Apply(Sizes);
BENCHMARK(CvThreshold)->Apply(Sizes);
BENCHMARK(AprilTag3)->Apply(Sizes);
BENCHMARK(ArucoDetect)->Apply(Sizes);

}  // namespace
