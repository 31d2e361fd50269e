// Degenerate and hostile input, maps with unknown IDs and mirrored types, and the
// printable generator read back by the detector.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "support/ordered_draws.hpp"
#include "zenith/camera/image_file_source.hpp"
#include "zenith/detect/blobs.hpp"
#include "zenith/detect/detector.hpp"
#include "zenith/detect/reference_search.hpp"
#include "zenith/detect/threshold.hpp"
#include "zenith/geometry/robot_config.hpp"
#include "zenith/io/error.hpp"
#include "zenith/io/files.hpp"
#include "zenith/landmark/codec.hpp"
#include "zenith/landmark/generator.hpp"
#include "zenith/sim/renderer.hpp"

#include "support/gaussian_dot.hpp"

// White-box: the selection networks are private to the detector.
#include "../../core/detect/median_network.hpp"

namespace zenith {
namespace {

sim::RenderedFrame RenderOne(int id, bool mirrored, int bit_depth = 8) {
  sim::Scene scene;
  scene.map.landmark_types["default"].mirrored = mirrored;
  MapLandmark l;
  l.id = id;
  l.z_m = 2.5;
  l.yaw_rad = 0.4;
  scene.map.landmarks.push_back(l);
  sim::RenderOptions options;
  options.bit_depth = bit_depth;
  return sim::Render(scene, MakeIdealCamera(640, 480, 400.0), MakeBasePose(0.05, -0.03, 0.0),
                     options);
}

TEST(DetectInput, DegenerateImagesGiveNoLandmarkAndNoCrash) {
  const detect::Detector detector;
  EXPECT_TRUE(detector.Detect(cv::Mat()).landmarks.empty());
  EXPECT_TRUE(detector.Detect(cv::Mat(1, 1, CV_8U, cv::Scalar(7))).landmarks.empty());
  EXPECT_TRUE(detector.Detect(cv::Mat(3, 5000, CV_8U, cv::Scalar(200))).landmarks.empty());
  EXPECT_TRUE(detector.Detect(cv::Mat(480, 640, CV_8U, cv::Scalar(255))).landmarks.empty());
  EXPECT_TRUE(detector.Detect(cv::Mat(480, 640, CV_8U, cv::Scalar(0))).landmarks.empty());
  EXPECT_TRUE(detector.Detect(cv::Mat(480, 640, CV_16U, cv::Scalar(65535))).landmarks.empty());
  cv::Mat noise(480, 640, CV_8U);
  cv::randu(noise, 0, 256);
  const auto r = detector.Detect(noise);
  EXPECT_TRUE(r.landmarks.empty());
  cv::Mat huge(6000, 8000, CV_8U, cv::Scalar(10));
  EXPECT_TRUE(detector.Detect(huge).landmarks.empty());
  EXPECT_THROW(detector.Detect(cv::Mat(10, 10, CV_32F)), InputError);
  EXPECT_THROW(detector.Detect(cv::Mat(10, 10, CV_8UC3)), InputError);
}

TEST(DetectInput, SixteenBitImagesDecodeLikeEightBit) {
  for (int depth : {10, 12, 16}) {
    const auto frame = RenderOne(530, false, depth);
    ASSERT_EQ(frame.image.depth(), CV_16U);
    const auto r = detect::Detector().Detect(frame.image);
    ASSERT_EQ(r.landmarks.size(), 1u) << depth;
    EXPECT_EQ(r.landmarks[0].id, 530);
    EXPECT_LT((r.landmarks[0].center_px - frame.landmarks[0].center_px).norm(), 0.1);
  }
}

// The 0-1 principle: a comparator network selects the median of every input exactly
// when it does so for every input of zeros and ones. All 2^n of them are run, 64 at a
// time, one per bit (min is AND, max is OR).
template <int Inputs>
void ExpectMedianOfEveryZeroOneInput() {
  constexpr auto& network = detect::kMedianNetwork<Inputs>;
  const std::uint64_t blocks = (std::uint64_t{1} << Inputs) / 64;
  std::uint64_t wrong = 0;
  for (std::uint64_t block = 0; block < blocks; ++block) {
    // Input i of bit j in this block is bit i of block * 64 + j.
    std::array<std::uint64_t, Inputs> wire{};
    for (int i = 0; i < Inputs; ++i) {
      if (i < 6) {
        for (int j = 0; j < 64; ++j) wire[i] |= static_cast<std::uint64_t>((j >> i) & 1) << j;
      } else {
        wire[i] = (block >> (i - 6)) & 1 ? ~std::uint64_t{0} : 0;
      }
    }
    for (int c = 0; c < network.size; ++c) {
      const auto [low, high] = network.comparators[c];
      const std::uint64_t smaller = wire[low] & wire[high];
      wire[high] |= wire[low];
      wire[low] = smaller;
    }
    // The median (Inputs / 2 values below it) is 1 when at most Inputs / 2 are 0.
    std::uint64_t expected = 0;
    for (int j = 0; j < 64; ++j) {
      const int ones = __builtin_popcountll(block * 64 + j);
      if (Inputs - ones <= Inputs / 2) expected |= std::uint64_t{1} << j;
    }
    wrong += __builtin_popcountll(wire[network.median] ^ expected);
  }
  EXPECT_EQ(wrong, 0u) << Inputs << " inputs";
}

TEST(DetectInput, MedianNetworksSelectTheMedianOfEveryZeroOneInput) {
  ExpectMedianOfEveryZeroOneInput<9>();   // 3 x 3 tile neighbourhoods
  ExpectMedianOfEveryZeroOneInput<16>();  // tile samples
  ExpectMedianOfEveryZeroOneInput<24>();  // ring samples
  EXPECT_EQ(detect::kMedianNetwork<24>.size, 108);
}

// Tile backgrounds against a plain computation of their definition: the median of each
// active tile's samples, then the median of its 3 x 3 neighbourhood of medians, inactive
// tiles standing in with the global background. The sizes leave partial tiles at the
// right and bottom edges; the clutter makes many tiles active.
TEST(DetectInput, TileBackgroundsAreMediansOfTheirNeighbourhoods) {
  for (auto [width, height] : {std::pair{640, 480}, std::pair{650, 490}}) {
    for (int stride : {4, 3}) {
      sim::Scene scene;
      for (int i = 0; i < 4; ++i) {
        sim::CeilingLamp lamp;
        lamp.shape = i % 2 ? sim::CeilingLamp::Shape::kDownlight : sim::CeilingLamp::Shape::kTube;
        lamp.center_world_m = {(i - 1.5) * 0.5, 0.3 * (i - 2), 2.6};
        scene.lamps.push_back(lamp);
      }
      sim::RenderOptions options;
      options.specks = 200;
      options.sun_patches = 2;
      options.read_noise_dn = 6.0;
      const auto frame = sim::Render(scene, MakeIdealCamera(width, height, 400.0),
                                     MakeBasePose(0.0, 0.0, 0.0), options);
      detect::ThresholdOptions threshold_options;
      threshold_options.sample_stride = stride;
      const auto t = detect::ComputeThreshold(frame.image, threshold_options);
      const int tile = t.tile_px;
      // Every tile's median (the active tiles' neighbours' too).
      std::vector<float> median(t.tile_active.size());
      int active = 0;
      for (int ty = 0; ty < t.tiles_y; ++ty) {
        for (int tx = 0; tx < t.tiles_x; ++tx) {
          active += t.tile_active[ty * t.tiles_x + tx];
          const int step = std::max(stride, tile / 8);
          std::vector<int> samples;
          for (int v = ty * tile + step / 2; v < std::min(height, (ty + 1) * tile); v += step) {
            for (int u = tx * tile + step / 2; u < std::min(width, (tx + 1) * tile); u += step)
              samples.push_back(frame.image.at<std::uint8_t>(v, u));
          }
          if (samples.empty())
            samples.push_back(frame.image.at<std::uint8_t>(ty * tile, tx * tile));
          std::sort(samples.begin(), samples.end());
          median[ty * t.tiles_x + tx] = static_cast<float>(samples[samples.size() / 2]);
        }
      }
      EXPECT_GT(active, 100) << width;
      int wrong = 0;
      for (int ty = 0; ty < t.tiles_y; ++ty) {
        for (int tx = 0; tx < t.tiles_x; ++tx) {
          if (!t.tile_active[ty * t.tiles_x + tx]) continue;
          std::vector<float> window;
          for (int y = std::max(0, ty - 1); y <= std::min(t.tiles_y - 1, ty + 1); ++y) {
            for (int x = std::max(0, tx - 1); x <= std::min(t.tiles_x - 1, tx + 1); ++x)
              window.push_back(median[y * t.tiles_x + x]);
          }
          std::sort(window.begin(), window.end());
          wrong += t.tile_background_dn[ty * t.tiles_x + tx] != window[window.size() / 2];
        }
      }
      EXPECT_EQ(wrong, 0) << width << "x" << height << " stride " << stride;
    }
  }
}

// Cause 1 of the detection issue: a smooth glow over a third of the frame must not set
// the noise or the level. The noise estimate stays at the read noise, and every tile
// with a dot is judged against its own background, dark or in the glow.
TEST(DetectInput, GlowsSetNeitherTheNoiseNorTheLevelOutsideThem) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    sim::RenderOptions options;
    options.glows = 1;
    options.glow_level_dn = 128.0;
    options.read_noise_dn = 2.0;
    options.seed = seed;
    const auto frame = sim::Render(sim::Scene{}, MakeIdealCamera(640, 480, 400.0),
                                   Eigen::Isometry3d::Identity(), options);
    const auto t = detect::ComputeThreshold(frame.image, {});
    EXPECT_GT(t.noise_dn, 1.0) << "seed " << seed;
    EXPECT_LT(t.noise_dn, 3.0) << "seed " << seed;
    // Dots 40 DN above the darkest background reach the floor level.
    EXPECT_LE(t.level_dn, 10.0 + 40.0) << "seed " << seed;
    for (int i = 0; i < t.tiles_x * t.tiles_y; ++i) {
      if (!t.tile_active[i]) continue;
      // A tile's level is its background plus the contrast (the floor at least).
      EXPECT_LE(t.tile_level_dn[i], std::max(t.level_dn, std::ceil(t.tile_background_dn[i] + 21.0)))
          << "seed " << seed << " tile " << i;
    }
  }
}

// A small dot touching a speck twice as bright (one blob at the tile's level, elongated):
// halfway from the level to the speck's peak the dot is gone, a quarter of the way both
// stand apart, so the blob comes apart into the two, each near its own centre.
TEST(DetectInput, ADotTouchingABrighterSpeckComesApart) {
  cv::Mat image(120, 160, CV_8U);
  cv::randn(image, 20, 2);
  cv::Mat sum;
  image.convertTo(sum, CV_32F);
  const Eigen::Vector2d dot(78.0, 60.0), speck(82.2, 60.0);  // 4.2 px apart
  test::AddGaussianDot(sum, dot, 60.0, 1.1);
  test::AddGaussianDot(sum, speck, 130.0, 1.1);
  sum.convertTo(image, CV_8U);
  detect::ThresholdOptions options;
  options.mode = detect::ThresholdOptions::Mode::kFixed;
  options.fixed_level_dn = 35.0;
  const detect::ThresholdResult level = detect::ComputeThreshold(image, options);
  cv::Mat bright = image >= 35, labels;
  ASSERT_EQ(cv::connectedComponents(bright, labels, 8), 2) << "one blob at the level";
  const auto blobs = detect::ExtractBlobs(image, level, detect::BlobOptions{});
  ASSERT_EQ(blobs.blobs.size(), 2u);
  for (const Eigen::Vector2d& centre : {dot, speck}) {
    bool found = false;
    for (const detect::Blob& b : blobs.blobs)
      found = found || (b.centroid_px - centre).norm() < 1.0;
    EXPECT_TRUE(found) << "no blob at " << centre.transpose();
  }
}

// A dot beside the bright side of a sunlight patch's edge, a strip of background just over
// the level: one long blob at the level, with the dot at one end. A quarter of the way up
// only the dot is left, disc-shaped, and it stands for the blob, centred on the dot.
TEST(DetectInput, ADotGrownIntoTheBrightSideOfItsBackgroundIsTheDot) {
  cv::Mat image(120, 160, CV_8U);
  cv::randn(image, 30, 1);
  image(cv::Rect(70, 0, 4, 120)) += cv::Scalar(15);  // 45 DN: over the level of 40
  cv::Mat sum;
  image.convertTo(sum, CV_32F);
  const Eigen::Vector2d dot(76.0, 60.0);
  test::AddGaussianDot(sum, dot, 120.0, 1.1);
  sum.convertTo(image, CV_8U);
  detect::ThresholdOptions options;
  options.mode = detect::ThresholdOptions::Mode::kFixed;
  options.fixed_level_dn = 40.0;
  const detect::ThresholdResult level = detect::ComputeThreshold(image, options);
  cv::Mat bright = image >= 40, labels, stats, centroids;
  ASSERT_EQ(cv::connectedComponentsWithStats(bright, labels, stats, centroids, 8), 2)
      << "the dot and the strip are one blob at the level";
  EXPECT_GT(stats.at<int>(1, cv::CC_STAT_AREA), 400);
  const auto blobs = detect::ExtractBlobs(image, level, detect::BlobOptions{});
  ASSERT_EQ(blobs.blobs.size(), 1u);
  const detect::Blob& b = blobs.blobs[0];
  EXPECT_LT((b.centroid_px - dot).norm(), 0.3) << b.centroid_px.transpose();
  EXPECT_LT(b.area_px, 30);
  EXPECT_LT(b.Elongation(), 1.5);
}

// Blob statistics against their definition, pixel by pixel: a pixel is bright at its
// level (its tile's, or on a glow's flank the tile's plane), blobs are 8-connected, and a
// pixel weighs max(value - background, 1) (the tile's, or its plane rounded). Automatic
// levels with saturated lamps (tiles whose level is full scale) and glows, and a fixed
// level below the background (weights clamped at 1), in 8 and 16 bits.
TEST(DetectInput, BlobWeightsAndCentroidsFollowTheirDefinition) {
  sim::Scene scene;
  for (int i = 0; i < 3; ++i) {
    sim::CeilingLamp lamp;
    lamp.shape = i % 2 ? sim::CeilingLamp::Shape::kDownlight : sim::CeilingLamp::Shape::kTube;
    lamp.center_world_m = {(i - 1) * 0.6, 0.2 * i, 2.6};
    scene.lamps.push_back(lamp);
  }
  sim::RenderOptions render;
  render.specks = 30;
  render.glows = 2;  // tiles on their flanks: levels and backgrounds are planes there
  render.glow_level_dn = 128.0;
  const auto frame =
      sim::Render(scene, MakeIdealCamera(640, 480, 400.0), MakeBasePose(0.0, 0.0, 0.0), render);
  cv::Mat wide;
  frame.image.convertTo(wide, CV_16U, 257.0);
  for (const cv::Mat& image : {frame.image, wide}) {
    for (bool fixed : {false, true}) {
      detect::ThresholdOptions options;
      if (fixed) {
        options.mode = detect::ThresholdOptions::Mode::kFixed;
        options.fixed_level_dn = (image.depth() == CV_8U ? 1 : 257) * 9.0;  // background 10
      }
      const auto t = detect::ComputeThreshold(image, options);
      const auto blobs = detect::ExtractBlobs(image, t, detect::BlobOptions{});
      ASSERT_FALSE(blobs.overflow);
      cv::Mat value, bright(image.size(), CV_8U), labels;
      image.convertTo(value, CV_32S);
      for (int v = 0; v < image.rows; ++v)
        for (int u = 0; u < image.cols; ++u)
          bright.at<std::uint8_t>(v, u) = value.at<int>(v, u) >= t.LevelAt(u, v);
      const int count = cv::connectedComponents(bright, labels, 8, CV_32S);
      std::vector<long long> area(count, 0), w(count, 0), wu(count, 0), wv(count, 0);
      for (int v = 0; v < image.rows; ++v) {
        for (int u = 0; u < image.cols; ++u) {
          const int l = labels.at<int>(v, u);
          if (l == 0) continue;
          const long long weight = std::max<long long>(
              value.at<int>(v, u) - static_cast<long long>(t.BackgroundAt(u, v)), 1);
          ++area[l];
          w[l] += weight;
          wu[l] += weight * u;
          wv[l] += weight * v;
        }
      }
      // Every component is one whole blob (a large one with its parts too), or the parts
      // that replaced it (found inside it, at a higher level).
      int whole = 0, matched = 0;
      std::vector<bool> replaced(count, false), kept_whole(count, false);
      for (const auto& b : blobs.blobs) {
        if (b.split) {
          replaced[labels.at<int>(static_cast<int>(std::lround(b.centroid_px.y())),
                                  static_cast<int>(std::lround(b.centroid_px.x())))] = true;
          continue;
        }
        ++whole;
        for (int l = 1; l < count; ++l) {
          if (area[l] != b.area_px || static_cast<double>(w[l]) != b.weight) continue;
          const Eigen::Vector2d c(static_cast<double>(wu[l]) / w[l],
                                  static_cast<double>(wv[l]) / w[l]);
          if ((c - b.centroid_px).norm() < 1e-9) {
            ++matched;
            kept_whole[l] = true;
            break;
          }
        }
      }
      int parted = 0;
      for (int l = 1; l < count; ++l) parted += replaced[l] && !kept_whole[l];
      EXPECT_EQ(whole + parted, count - 1) << image.depth() << " fixed " << fixed;
      EXPECT_EQ(matched, whole) << image.depth() << " fixed " << fixed;
      EXPECT_GT(whole, fixed ? 0 : 20);
      int sloped = 0;
      for (int i = 0; i < t.tiles_x * t.tiles_y; ++i) sloped += t.Sloped(i);
      if (!fixed) {
        EXPECT_GT(sloped, 3) << image.depth();
      }
    }
  }
}

// The 8-bit image and the same image times 257 in 16 bits must give the same detections:
// the 8-bit stages run SIMD steps (masked row ends, byte-lane ring medians, register
// sums), the 16-bit ones plain loops over the same arithmetic. Every level, median and
// weight scales by 257 exactly, so the results agree to rounding.
TEST(DetectInput, EightBitSimdPathsAgreeWithSixteenBitLoops) {
  int compared = 0;
  for (auto [width, height] : {std::pair{640, 480}, std::pair{1280, 1024}}) {
    for (int seed = 1; seed <= 6; ++seed) {
      std::mt19937_64 rng(seed);
      std::uniform_real_distribution<double> unit(-1.0, 1.0);
      sim::Scene scene;
      const auto ids = SelectIds(12, 2, 2);
      for (int i = 0; i < 12; ++i) {
        MapLandmark l;
        l.id = ids[i];
        l.x_m = (i % 4 - 1.5) * 0.6 + 0.1 * unit(rng);
        l.y_m = (i / 4 - 1.0) * 0.6 + 0.1 * unit(rng);
        l.z_m = 2.5 + 0.3 * unit(rng);
        l.yaw_rad = 3.0 * unit(rng);
        scene.map.landmarks.push_back(l);
      }
      for (int i = 0; i < 3; ++i) {
        sim::CeilingLamp lamp;
        lamp.shape = i % 2 ? sim::CeilingLamp::Shape::kDownlight : sim::CeilingLamp::Shape::kTube;
        lamp.center_world_m = {unit(rng), unit(rng), 2.6};
        scene.lamps.push_back(lamp);
      }
      sim::RenderOptions options;
      options.specks = 20;
      options.sun_patches = 1;
      options.seed = static_cast<std::uint64_t>(seed);
      // The camera off centre, so that landmarks sit on every border.
      const Eigen::Vector2d offset_m = 0.3 * test::DrawVector2(unit, rng);
      const auto frame = sim::Render(scene, MakeIdealCamera(width, height, width * 0.625),
                                     MakeBasePose(offset_m.x(), offset_m.y(), 0.0), options);
      cv::Mat wide;
      frame.image.convertTo(wide, CV_16U, 257.0);
      // The full-resolution stages only: the second look averages 2 x 2 pixels into each
      // depth's integers, which round differently (by up to 0.01 px in the centroids).
      // Flat levels: a plane's level (on a sloped tile) is judged by the same scalar code in
      // both depths, and its fraction, unlike a whole tile level's, falls between the
      // integers differently with the 16-bit noise estimate's 16-DN bins.
      detect::DetectorOptions options_full_resolution;
      options_full_resolution.second_look.enabled = false;
      options_full_resolution.threshold.level_follows_background_slope = false;
      const detect::Detector detector(options_full_resolution);
      const auto narrow_result = detector.Detect(frame.image);
      const auto wide_result = detector.Detect(wide);
      EXPECT_EQ(narrow_result.blob_count, wide_result.blob_count) << seed;
      EXPECT_EQ(narrow_result.dot_count, wide_result.dot_count) << seed;
      EXPECT_EQ(narrow_result.rejected.size(), wide_result.rejected.size()) << seed;
      ASSERT_EQ(narrow_result.landmarks.size(), wide_result.landmarks.size()) << seed;
      for (std::size_t i = 0; i < narrow_result.landmarks.size(); ++i) {
        const auto& a = narrow_result.landmarks[i];
        const auto& b = wide_result.landmarks[i];
        EXPECT_EQ(a.id, b.id);
        EXPECT_LT((a.center_px - b.center_px).norm(), 1e-6);
        ASSERT_EQ(a.dots.size(), b.dots.size());
        for (std::size_t k = 0; k < a.dots.size(); ++k)
          EXPECT_LT((a.dots[k].center_px - b.dots[k].center_px).norm(), 1e-6);
        ++compared;
      }
    }
  }
  std::printf("%d landmarks compared\n", compared);
  EXPECT_GE(compared, 60);
}

// A landmark's dots form small right triangles of their own (here (2,0), (3,0), (3,1)
// and (3,1), (3,0), (2,0) mirrored): a triple implying a pitch narrower than its dots is
// dropped, the references' triple kept.
TEST(DetectInput, TriplesImplyingAPitchNarrowerThanTheirDotsAreDropped) {
  const double pitch = 10.0;
  std::vector<Eigen::Vector2d> points;
  for (const auto& [x, y] : {std::pair{0, 0}, {3, 0}, {3, 3}, {2, 0}, {3, 1}})
    points.emplace_back(100 + pitch * x, 50 + pitch * y);
  const std::vector<int> group = {0, 1, 2, 3, 4};
  const auto legs = [&](double dot_diameter_px, double max_ratio) {
    detect::ReferenceSearchOptions options;
    options.max_dot_pitch_ratio = max_ratio;
    const std::vector<double> diameters(points.size(), dot_diameter_px), flux(points.size(), 1.0);
    std::vector<double> found;
    for (const auto& t :
         detect::FindReferenceTriples(points, diameters, flux, group, options, {}, {}).triples)
      found.push_back(t.leg_px);
    return found;
  };
  // Dots 0.45 pitches wide: the 1-pitch triangle implies a third of the pitch.
  const auto kept = legs(0.45 * pitch, 1.0);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_NEAR(kept[0], 3 * pitch, 1e-9);
  // Without the test, or with dots too small to tell, the small triangle is a candidate.
  EXPECT_EQ(legs(0.45 * pitch, 1e9).size(), 2u);
  EXPECT_EQ(legs(0.2 * pitch, 1.0).size(), 2u);
  detect::ReferenceSearchOptions bad;
  bad.max_dot_pitch_ratio = 0.0;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("max_dot_pitch_ratio"), std::string::npos);
}

// Points of an n x n lattice at `pitch` px, every one a dot of the same flux.
struct Lattice {
  std::vector<Eigen::Vector2d> points;
  std::vector<double> diameters, flux;
  std::vector<int> group;
};
Lattice MakeLattice(int n, double pitch) {
  Lattice l;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      l.group.push_back(static_cast<int>(l.points.size()));
      l.points.emplace_back(50 + pitch * i, 40 + pitch * j);
    }
  }
  l.diameters.assign(l.points.size(), 0.3 * pitch);
  l.flux.assign(l.points.size(), 1.0);
  return l;
}

// In a lattice the fourth corner of every triple is a lattice point: a dot, where a
// landmark's orientation cell (0,3) is always empty. Only triples whose fourth corner
// falls outside the lattice remain.
TEST(ReferenceSearch, ALatticeYieldsNoTripleWhoseOrientationCellIsLit) {
  const double pitch = 10.0;
  const int n = 12;
  const Lattice l = MakeLattice(n, pitch);
  const detect::ReferenceSearchOptions options;
  const detect::GroupingOptions grouping;
  const auto with_test =
      detect::FindReferenceTriples(l.points, l.diameters, l.flux, l.group, options, grouping, {});
  for (const auto& t : with_test.triples) {
    const Eigen::Vector2d d = l.points[t.a] + l.points[t.c] - l.points[t.b];
    const Eigen::Vector2d cell = (d - l.points[0]) / pitch;
    const bool inside =
        cell.x() > -0.5 && cell.x() < n - 0.5 && cell.y() > -0.5 && cell.y() < n - 0.5;
    EXPECT_FALSE(inside) << "fourth corner (" << d.x() << ", " << d.y() << ") is a dot";
  }
  // A dot too faint to be one of the landmark's (below min_relative_flux of the
  // references) does not light the cell: with every other dot faint, more triples remain.
  detect::OrientationCellTest never;
  never.min_relative_flux = 1e9;
  const auto without_test = detect::FindReferenceTriples(l.points, l.diameters, l.flux, l.group,
                                                         options, grouping, never);
  std::printf("lattice %dx%d: %zu triples with the orientation-cell test, %zu without\n", n, n,
              with_test.triples.size(), without_test.triples.size());
  EXPECT_GT(without_test.triples.size(), 4 * with_test.triples.size());
  EXPECT_EQ(with_test.over_budget, 0);
}

// The budget keeps the smallest triples of a group and counts the rest; a landmark's
// references come early in that order.
TEST(ReferenceSearch, TheBudgetKeepsTheSmallestTriplesAndCountsTheRest) {
  const Lattice l = MakeLattice(12, 10.0);
  detect::OrientationCellTest never;
  never.min_relative_flux = 1e9;
  const detect::GroupingOptions grouping;
  detect::ReferenceSearchOptions unlimited;
  unlimited.max_triples_per_dot = 1 << 20;
  const auto all = detect::FindReferenceTriples(l.points, l.diameters, l.flux, l.group, unlimited,
                                                grouping, never);
  detect::ReferenceSearchOptions tight = unlimited;
  tight.max_triples_per_dot = 2;
  const auto kept =
      detect::FindReferenceTriples(l.points, l.diameters, l.flux, l.group, tight, grouping, never);
  const std::size_t budget = 2 * l.group.size();
  ASSERT_GT(all.triples.size(), budget);
  ASSERT_EQ(kept.triples.size(), budget);
  EXPECT_EQ(kept.over_budget, static_cast<int>(all.triples.size() - budget));
  for (std::size_t i = 0; i < budget; ++i) {
    EXPECT_DOUBLE_EQ(kept.triples[i].leg_px, all.triples[i].leg_px) << i;
    if (i > 0) {
      EXPECT_LE(kept.triples[i - 1].leg_px, kept.triples[i].leg_px);
    }
  }
  detect::ReferenceSearchOptions bad;
  bad.max_triples_per_dot = 0;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("max_triples_per_dot"), std::string::npos);
  bad = {};
  bad.max_neighbours = 1;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("max_neighbours"), std::string::npos);
}

// A back-lit perforated panel: six lattices of 13 x 13 dots at 12 px, no landmark. The
// search stays bounded: the orientation-cell test drops the lattice's squares, and each
// dot pairs only its max_neighbours nearest. (Before both, this frame took 1,043,496
// grid fits and 450 ms; a 240 x 180 fuzz input of such dots 280,401.)
TEST(DetectInput, APerforatedPanelGivesNoLandmarkAndFewGridFits) {
  cv::Mat image(480, 640, CV_8UC1, cv::Scalar(20));
  int dots = 0;
  for (int panel_v = 0; panel_v < 2; ++panel_v) {
    for (int panel_u = 0; panel_u < 3; ++panel_u) {
      for (int j = 0; j < 13; ++j) {
        for (int i = 0; i < 13; ++i) {
          cv::circle(image, cv::Point(24 + panel_u * 224 + 12 * i, 40 + panel_v * 224 + 12 * j), 2,
                     cv::Scalar(200), cv::FILLED);
          ++dots;
        }
      }
    }
  }
  cv::GaussianBlur(image, image, cv::Size(5, 5), 1.0);
  detect::Detector detector;
  const auto r = detector.Detect(image);
  std::printf("panel: %d dots, %d groups, %d grid fits, %d over budget\n", r.dot_count,
              r.group_count, r.reference_triples, r.triples_over_budget);
  EXPECT_EQ(r.landmarks.size() + r.unknown.size(), 0u);
  EXPECT_GE(r.dot_count, dots * 9 / 10);
  EXPECT_GE(r.group_count, 6);
  EXPECT_LE(r.reference_triples, 16 * dots);  // measured 10.6 per dot (1,029 per dot before)
}

TEST(DetectInput, WithAMapUnknownIdsAreNeverLandmarks) {
  const auto frame = RenderOne(530, false);
  LandmarkMap map;
  MapLandmark other;
  other.id = 1094;
  map.landmarks.push_back(other);
  detect::Detector detector;
  detector.SetMap(map);
  const auto r = detector.Detect(frame.image);
  EXPECT_TRUE(r.landmarks.empty());
  ASSERT_EQ(r.unknown.size(), 1u);
  EXPECT_EQ(r.unknown[0].id, 530);
}

TEST(DetectInput, MirroredTypesDecodeThroughTheReflection) {
  // 2 is cell (1,0); mirrored it is drawn at (3,2), which unmirrored reads as 2048.
  const auto frame = RenderOne(2, true);
  EXPECT_EQ(detect::Detector().Detect(frame.image).landmarks.at(0).id, 2048);
  LandmarkMap map;
  map.landmark_types["mirrored"] = LandmarkType{0.05, 0.02, true};
  MapLandmark l;
  l.id = 2;
  l.type = "mirrored";
  map.landmarks.push_back(l);
  detect::Detector detector;
  detector.SetMap(map);
  const auto r = detector.Detect(frame.image);
  ASSERT_EQ(r.landmarks.size(), 1u);
  EXPECT_EQ(r.landmarks[0].id, 2);
  EXPECT_EQ(r.landmarks[0].type, "mirrored");
}

TEST(DetectInput, CalibrationOfAnotherSizeIsAClearError) {
  detect::Detector detector;
  detector.SetCamera(MakeIdealCamera(1280, 1024, 800.0));
  try {
    detector.Detect(RenderOne(530, false).image);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("1280x1024"), std::string::npos) << e.what();
  }
}

TEST(DetectInput, LandmarkHalfOutsideTheImageIsRejected) {
  sim::Scene scene;
  MapLandmark l;
  l.id = 530;
  l.z_m = 2.5;
  scene.map.landmarks.push_back(l);
  // The landmark centre 3 px inside the left edge: about half of it is outside.
  const double x = -(319.5 - 3) / 400.0 * 2.5;
  const auto frame =
      sim::Render(scene, MakeIdealCamera(640, 480, 400.0), MakeBasePose(-x, 0.0, 0.0), {});
  EXPECT_TRUE(detect::Detector().Detect(frame.image).landmarks.empty());
}

// Large landmarks close to the left edge: their dots' centroid windows (9-10 px) are cut
// by the edge, and must still be measured in bounds and, where the dots are whole, on
// target.
TEST(DetectInput, LargeLandmarksAtTheImageEdgeAreMeasuredInBounds) {
  for (const double height_m : {0.9, 0.5}) {  // pitches of 22 and 40 px
    sim::Scene scene;
    MapLandmark l;
    l.id = 530;
    l.z_m = height_m;
    scene.map.landmarks.push_back(l);
    // The first column of dots 3 px from the left edge (the centre 1.5 pitches further).
    const double pitch_px = 400.0 * 0.05 / l.z_m, first_column_px = 3.0;
    const double x = -(319.5 - first_column_px - 1.5 * pitch_px) / 400.0 * l.z_m;
    const auto frame =
        sim::Render(scene, MakeIdealCamera(640, 480, 400.0), MakeBasePose(-x, 0.0, 0.0), {});
    ASSERT_EQ(frame.landmarks.size(), 1u);
    detect::DetectorOptions options;
    options.grid.border_margin = 0.05;  // cell centres 2 px inside suffice here
    const auto result = detect::Detector(options).Detect(frame.image);
    ASSERT_EQ(result.landmarks.size(), 1u) << "pitch " << pitch_px;
    EXPECT_EQ(result.landmarks[0].id, 530);
    for (const auto& dot : result.landmarks[0].dots) {
      for (const auto& truth : frame.landmarks[0].dots) {
        // Dots of 0.4 pitches: whole where their centre is a radius and more inside.
        if (truth.cell == dot.cell && truth.center_px.x() > 0.25 * pitch_px) {
          EXPECT_LT((dot.center_px - truth.center_px).norm(), 0.2) << "pitch " << pitch_px;
        }
      }
    }
  }
}

TEST(DetectInput, CorruptAndMissingFilesAreClearErrors) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("zenith_corrupt_" + std::to_string(::getpid()) + ".png"))
                               .string();
  WriteFileAtomic(path, std::string("\x89PNG\r\n\x1a\n garbage that is not a png"));
  EXPECT_THROW(camera::ReadGreyImage(path), InputError);
  WriteFileAtomic(path, "");
  EXPECT_THROW(camera::ReadGreyImage(path), InputError);
  std::filesystem::remove(path);
  EXPECT_THROW(camera::ReadGreyImage("/no/such/image.png"), InputError);
}

TEST(DetectInput, ColourImagesAreReadAsGrey) {
  const auto frame = RenderOne(530, false);
  cv::Mat colour;
  cv::cvtColor(frame.image, colour, cv::COLOR_GRAY2BGR);
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("zenith_colour_" + std::to_string(::getpid()) + ".png"))
                               .string();
  cv::imwrite(path, colour);
  const cv::Mat grey = camera::ReadGreyImage(path);
  std::filesystem::remove(path);
  EXPECT_EQ(grey.channels(), 1);
  EXPECT_EQ(detect::Detector().Detect(grey).landmarks.at(0).id, 530);
}

// The printed dots, seen as the camera sees retro-reflectors (bright on dark; the ink of
// the marks and text does not reflect), decode to the printed ID: the generator and the
// detector agree on orientation and bit order.
TEST(Generator, PrintedLandmarkDecodesToItsId) {
  for (int id : {2, 530, 1094, 0x6FF6}) {
    Drawing d = DrawLandmark(id, LandmarkType{}, "default");
    d.lines.clear();
    d.texts.clear();
    cv::Mat image = DrawingToImage(d, 30.0);
    cv::Mat inverted = 255 - image;
    cv::Mat padded;
    cv::copyMakeBorder(inverted, padded, 40, 40, 40, 40, cv::BORDER_CONSTANT, cv::Scalar(0));
    const auto r = detect::Detector().Detect(padded);
    ASSERT_EQ(r.landmarks.size(), 1u) << id;
    EXPECT_EQ(r.landmarks[0].id, id);
    EXPECT_NEAR(r.landmarks[0].yaw_image_rad, 0.0, 0.01);           // +X to the right on the sheet
    EXPECT_NEAR(r.landmarks[0].pitch_px, 0.05 / 0.0254 * 30, 0.3);  // 50 mm at 30 dpi
  }
}

TEST(Generator, WritesSvgPdfAndPngWithScale) {
  const Drawing d = DrawLandmark(530, LandmarkType{}, "default");
  // The label is 190 mm wide and 206.2 mm high; the SVG says so in millimetres.
  ASSERT_NEAR(d.width_m, 0.190, 1e-12);
  ASSERT_NEAR(d.height_m, 0.2062, 1e-12);
  const std::string svg = DrawingToSvg(d);
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("width=\"190mm\" height=\"206.2mm\" viewBox=\"0 0 190 206.2\""),
            std::string::npos)
      << svg.substr(0, 300);
  const std::string pdf =
      DrawingsToPdf(DrawSheets({2, 4, 6, 18, 20}, LandmarkType{}, "default", Paper::kA4));
  EXPECT_EQ(pdf.rfind("%PDF-1.", 0), 0u);
  EXPECT_NE(pdf.find("%%EOF"), std::string::npos);
  EXPECT_NE(pdf.find("/Count 5"), std::string::npos);  // one 190 mm label per A4 page
  EXPECT_NE(pdf.find("/MediaBox [ 0 0 595.275591 841.889764 ]"), std::string::npos);  // A4, pt
  const std::string png = EncodePngWithDpi(DrawingToImage(d, 300.0), 300.0);
  EXPECT_NE(png.find("pHYs"), std::string::npos);
  const cv::Mat back =
      cv::imdecode(std::vector<unsigned char>(png.begin(), png.end()), cv::IMREAD_GRAYSCALE);
  EXPECT_EQ(back.cols, static_cast<int>(std::lround(d.width_m / 0.0254 * 300)));
}

}  // namespace
}  // namespace zenith
