// Keyframe selection (core/map/keyframes): what it keeps of a robot filmed at 30 Hz, and
// that the map built from the keyframes alone is the map built from every frame.
#include <gtest/gtest.h>

#include <cmath>

#include "support/warehouse.hpp"
#include "zenith/map/keyframes.hpp"
#include "zenith/map/map_builder.hpp"

namespace zenith::map {
namespace {

detect::Detection Seen(int id, double x_px, double y_px, double pitch_px = 8.0) {
  detect::Detection d;
  d.id = id;
  d.center_px = {x_px, y_px};
  d.pitch_px = pitch_px;
  return d;
}
FrameObservation Frame(std::vector<detect::Detection> landmarks) {
  FrameObservation f;
  f.landmarks = std::move(landmarks);
  return f;
}

TEST(Keyframes, NewViewsAreKeptAndRepeatsAreNot) {
  KeyframeSelector selector;                      // 2 pitches: 16 px here
  EXPECT_FALSE(selector.Accept("a", Frame({})));  // nothing seen
  EXPECT_TRUE(selector.Accept("a", Frame({Seen(7, 100, 100)})));
  EXPECT_FALSE(selector.Accept("a", Frame({Seen(7, 100, 100)})));  // standing still
  EXPECT_FALSE(selector.Accept("a", Frame({Seen(7, 110, 105)})));  // 11 px
  EXPECT_TRUE(selector.Accept("a", Frame({Seen(7, 117, 100)})));   // 17 px
  EXPECT_TRUE(selector.Accept("a", Frame({Seen(7, 117, 100), Seen(9, 300, 200)})));  // a new one
  EXPECT_TRUE(selector.Accept("a", Frame({Seen(9, 300, 200)})));  // one no longer seen
  EXPECT_TRUE(selector.Accept("b", Frame({Seen(9, 300, 200)})));  // robots apart
  EXPECT_FALSE(selector.Accept("b", Frame({Seen(9, 301, 200)})));
  selector.Reset("b");
  EXPECT_TRUE(selector.Accept("b", Frame({Seen(9, 301, 200)})));
  // The median: one landmark misread far off does not make a keyframe.
  EXPECT_TRUE(selector.Accept("c", Frame({Seen(1, 0, 0), Seen(2, 50, 0), Seen(3, 90, 0)})));
  EXPECT_FALSE(selector.Accept("c", Frame({Seen(1, 1, 0), Seen(2, 51, 0), Seen(3, 190, 0)})));
}

TEST(Keyframes, InvalidOptionsAreRefused) {
  KeyframeOptions options;
  options.min_motion_pitches = 0;
  EXPECT_FALSE(options.IsValid(nullptr));
  EXPECT_THROW(KeyframeSelector{options}, std::exception);
}

// A robot filmed at about 30 Hz (200 frames per landmark): the keyframes are a small
// part of the frames, and their map is as good as every frame's.
TEST(Keyframes, TheMapFromKeyframesIsTheMapFromEveryFrame) {
  const test::Warehouse w = test::MakeWarehouse(1, 200);
  KeyframeSelector selector;
  std::vector<FrameObservation> keyframes;
  for (const auto& f : w.frames)
    if (selector.Accept("robot", f)) keyframes.push_back(f);
  MapBuildOptions options;
  options.reference_id = w.scene.map.landmarks.front().id;
  options.vet = false;
  const MapBuildResult all =
      BuildMap(w.frames, w.camera, w.robot, w.scene.map.landmark_types, options);
  const MapBuildResult kept =
      BuildMap(keyframes, w.camera, w.robot, w.scene.map.landmark_types, options);
  for (const auto& l : all.optimized.landmarks)
    ASSERT_NE(kept.optimized.Find(l.id), nullptr) << "landmark " << l.id << " not mapped";
  const test::MapError all_error = test::CompareWithTruth(w.scene.map, all.optimized);
  const test::MapError kept_error = test::CompareWithTruth(w.scene.map, kept.optimized);
  const double fraction = double(keyframes.size()) / w.frames.size();
  std::cout << "figure: keyframes " << keyframes.size() << " of " << w.frames.size() << " frames ("
            << 100 * fraction << " %); map build " << all.summary.solve_seconds << " s -> "
            << kept.summary.solve_seconds << " s; shape error " << 1e3 * all_error.shape_rms_m
            << " -> " << 1e3 * kept_error.shape_rms_m << " mm RMS\n";
  EXPECT_EQ(kept.optimized.landmarks.size(), all.optimized.landmarks.size());
  EXPECT_LT(fraction, 0.25);
  // The truth's shape to a millimetre either way (0.4 mm from 20 frames per landmark,
  // zenith_map_scale_bench), the keyframes' within half a millimetre of every frame's.
  EXPECT_LT(kept_error.shape_rms_m, 0.001);
  EXPECT_LT(kept_error.shape_rms_m, all_error.shape_rms_m + 0.0005);
}

}  // namespace
}  // namespace zenith::map
