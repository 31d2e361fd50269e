// Frames nobody here drew: every photograph among OpenCV's sample images (Debian's
// opencv-doc: keyboards, chessboards, buildings, faces, fruit, text), as they are and
// inverted (bright texture on dark, as an IR camera sees a ceiling), through the
// detector without a map (map building) and with the map of an installation. None holds
// a landmark, so whatever is found is false.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "zenith/detect/detector.hpp"
#include "zenith/sim/scenario.hpp"

namespace zenith {
namespace {

std::vector<cv::Mat> SamplePhotographs() {
  std::vector<cv::Mat> images;
  const std::filesystem::path folder = "/usr/share/doc/opencv-doc/examples/data";
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
    const std::string ext = entry.path().extension().string();
    if (ext != ".jpg" && ext != ".png") continue;
    cv::Mat image = cv::imread(entry.path().string(), cv::IMREAD_GRAYSCALE);
    if (!image.empty()) images.push_back(image);
  }
  return images;
}

int FalseLandmarks(const detect::Detector& detector, const std::vector<cv::Mat>& images,
                   bool inverted) {
  int found = 0;
  for (const cv::Mat& image : images) {
    const cv::Mat frame = inverted ? cv::Mat(255 - image) : image;
    found += static_cast<int>(detector.Detect(frame).landmarks.size());
  }
  return found;
}

// Measured: none in the 182 frames, with a map or without. Before the detector counted
// every blob of the frame on a landmark (blobs_on_landmark), 3 without a map (right04.jpg
// as it is, text_motion.jpg and digits.png inverted: 4-7 dots at 5.5-6.2 px pitch in fine
// texture) and 1 with a map (the 4-dot ID 128 in the inverted page of digits); 19 without
// a map before it checked the places around a grid for a lattice (a keyboard's keys
// passed for landmarks).
constexpr int kMaxWithoutMap = 0;
constexpr int kMaxWithMap = 0;

TEST(RealImages, OpenCvSamplePhotographsHoldNoLandmark) {
  const std::vector<cv::Mat> images = SamplePhotographs();
  ASSERT_GE(images.size(), 80u) << "OpenCV samples missing: install opencv-doc";
  detect::Detector no_map, with_map, leds_with_map;
  with_map.SetMap(sim::MakeScenario("level_clean", 1, 7).scene.map);
  leds_with_map.SetMap(sim::MakeScenario("dim_leds", 1, 7).scene.map);
  int total_without_map = 0, total_with_map = 0;
  for (bool inverted : {false, true}) {
    const int without_map = FalseLandmarks(no_map, images, inverted);
    const int map = FalseLandmarks(with_map, images, inverted);
    const int leds = FalseLandmarks(leds_with_map, images, inverted);
    std::printf(
        "%zu photographs%s: %d false landmarks without a map, %d with a map, %d with an "
        "LED-board map\n",
        images.size(), inverted ? " inverted" : "", without_map, map, leds);
    total_without_map += without_map;
    total_with_map += map + leds;
  }
  EXPECT_LE(total_without_map, kMaxWithoutMap);
  EXPECT_LE(total_with_map, kMaxWithMap);
}

}  // namespace
}  // namespace zenith
