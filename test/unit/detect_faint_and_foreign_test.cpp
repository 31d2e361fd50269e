// The detector's ways past what a clean frame shows: the second look at half resolution
// and smoothed (dots too faint for the full-resolution level), a foreign blob beside a landmark (a
// speck) and a landmark compressed along one axis (a wide lens's corner seen without
// its calibration), the last two tolerated where the map confirms the landmark. Each is
// checked both ways: what it finds, and that without it the same frames fail.
#include <gtest/gtest.h>

#include <bitset>
#include <cmath>
#include <functional>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>

#include "support/ordered_draws.hpp"
#include "zenith/detect/blobs.hpp"
#include "zenith/detect/detector.hpp"
#include "zenith/detect/threshold.hpp"
#include "zenith/geometry/robot_config.hpp"
#include "zenith/landmark/codec.hpp"
#include "zenith/sim/renderer.hpp"

#include "support/gaussian_dot.hpp"

namespace zenith {
namespace {

constexpr double kFocalPx = 400.0;
constexpr double kCentreTolerancePx = 0.3;  // half-resolution centroids, faint dots
// Dots of a 5 px pitch landmark (about 2 px across) so faint that the full-resolution
// level finds half of the landmarks, as in a wide lens's corners at the edge of the
// illuminator's beam.
constexpr double kFaintFineDotDn = 40.0;

struct Frame {
  sim::Scene scene;
  sim::RenderedFrame rendered;
};

// One landmark of `id` at `pitch_px`, somewhere in the image; `dot_level_dn` sets how
// bright its dots are (200 is the simulator's default, well above any level). A camera
// whose fy is `compression` times its fx compresses the landmark along v by that much.
Frame RenderLandmark(int id, double dot_level_dn, std::uint64_t seed, double compression = 1.0,
                     double pitch_px = 10.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Frame f;
  MapLandmark l;
  l.id = id;
  l.z_m = kFocalPx * 0.05 / pitch_px;
  l.yaw_rad = M_PI * unit(rng);
  f.scene.map.landmarks.push_back(l);
  f.scene.map.reference_id = id;
  CameraModel camera = MakeIdealCamera(640, 480, kFocalPx);
  camera.fy_px *= compression;
  sim::RenderOptions options;
  options.dot_level_dn = dot_level_dn;
  options.exposure = std::pow(l.z_m / options.reference_distance_m, 2);
  options.seed = seed;
  const Eigen::Vector2d offset = test::DrawVector2(unit, rng);
  const Eigen::Isometry3d T_world_camera =
      MakeBasePose(0.5 * offset.x() * l.z_m, 0.4 * offset.y() * l.z_m, 0.0, 0.0, 0.0);
  f.rendered = sim::Render(f.scene, camera, T_world_camera, options);
  return f;
}

// Renders `id` at 200 DN for each seed in [first, last] and calls check on every view
// where the landmark is fully visible; returns how many there were.
int ForEachVisibleView(
    int id, std::uint64_t first, std::uint64_t last,
    const std::function<void(const Frame&, const sim::LandmarkTruth&, std::uint64_t)>& check) {
  int counted = 0;
  for (std::uint64_t seed = first; seed <= last; ++seed) {
    const Frame f = RenderLandmark(id, 200.0, seed);
    const sim::LandmarkTruth& truth = f.rendered.landmarks.front();
    if (!truth.fully_visible) continue;
    ++counted;
    check(f, truth, seed);
  }
  return counted;
}

const detect::Detection* Find(const detect::DetectionResult& r, const sim::LandmarkTruth& t) {
  for (const auto& d : r.landmarks)
    if (d.id == t.id && (d.center_px - t.center_px).norm() < t.pitch_px) return &d;
  return nullptr;
}

// Dots whose peaks reach about 16 DN above the background (noise 2 DN), at the level
// the full resolution cannot lower (8 x the noise, 16 DN, above the 6 % floor): some of
// a landmark's dots pass it, the landmark often does not. At half resolution (half the
// noise) more are found. (Measured: 24 of 40 found, 16 without the second look.)
TEST(SecondLook, FindsLandmarksTooFaintForTheFullResolutionLevel) {
  detect::DetectorOptions without;
  without.second_look.enabled = false;
  const auto ids = AllValidIds();
  int counted = 0, found = 0, found_without = 0;
  double worst_centre_px = 0.0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const Frame f = RenderLandmark(ids[(seed * 97) % ids.size()], 25.0, seed);
    ASSERT_EQ(f.rendered.landmarks.size(), 1u);
    const sim::LandmarkTruth& truth = f.rendered.landmarks.front();
    if (!truth.fully_visible) continue;
    ++counted;
    detect::Detector detector, full_only(without);
    detector.SetMap(f.scene.map);
    full_only.SetMap(f.scene.map);
    const detect::DetectionResult r = detector.Detect(f.rendered.image);
    const bool at_full_resolution = Find(full_only.Detect(f.rendered.image), truth) != nullptr;
    found_without += at_full_resolution;
    if (const detect::Detection* d = Find(r, truth)) {
      ++found;
      EXPECT_EQ(r.second_look_landmarks, at_full_resolution ? 0 : 1);
      worst_centre_px = std::max(worst_centre_px, (d->center_px - truth.center_px).norm());
    }
    EXPECT_EQ(r.landmarks.size() + r.unknown.size(), Find(r, truth) ? 1u : 0u) << "seed " << seed;
  }
  std::printf("faint: %d of %d found (without the second look %d), worst centre %.3f px\n", found,
              counted, found_without, worst_centre_px);
  ASSERT_GE(counted, 30);
  EXPECT_GE(found, 0.55 * counted);
  EXPECT_GE(found - found_without, 0.15 * counted);
  EXPECT_LE(worst_centre_px, kCentreTolerancePx);
}

// Landmarks of 5 px pitch, too fine for half resolution, with dots too faint for the
// full-resolution level: the smoothed look finds them where the half-resolution look
// alone does not, its centres as accurate. (Measured: 28 of 40 found, 20 without the
// smoothed look; at 35 DN 20 and 12, at 50 DN 36 and 32.)
TEST(SecondLook, TheSmoothedLookFindsFaintLandmarksTooFineForHalfResolution) {
  detect::DetectorOptions half_only;
  half_only.second_look.smoothing_sigma_px = 0.0;
  const auto ids = AllValidIds();
  int counted = 0, found = 0, found_half_only = 0;
  double worst_centre_px = 0.0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const Frame f = RenderLandmark(ids[(seed * 89) % ids.size()], kFaintFineDotDn, seed, 1.0, 5.0);
    ASSERT_EQ(f.rendered.landmarks.size(), 1u);
    const sim::LandmarkTruth& truth = f.rendered.landmarks.front();
    if (!truth.fully_visible) continue;
    ++counted;
    detect::Detector detector, without(half_only);
    detector.SetMap(f.scene.map);
    without.SetMap(f.scene.map);
    found_half_only += Find(without.Detect(f.rendered.image), truth) != nullptr;
    const detect::DetectionResult r = detector.Detect(f.rendered.image);
    if (const detect::Detection* d = Find(r, truth)) {
      ++found;
      worst_centre_px = std::max(worst_centre_px, (d->center_px - truth.center_px).norm());
    }
    EXPECT_EQ(r.landmarks.size() + r.unknown.size(), Find(r, truth) ? 1u : 0u) << "seed " << seed;
  }
  std::printf(
      "faint at 5 px pitch: %d of %d found (without the smoothed look %d), worst centre %.3f px\n",
      found, counted, found_half_only, worst_centre_px);
  ASSERT_GE(counted, 30);
  EXPECT_GE(found, 0.6 * counted);
  EXPECT_GE(found - found_half_only, 0.15 * counted);
  EXPECT_LE(worst_centre_px, kCentreTolerancePx);
}

// Bright landmarks are found at full resolution and the second look adds nothing.
TEST(SecondLook, LeavesBrightLandmarksToTheFullResolution) {
  const Frame f = RenderLandmark(AllValidIds()[100], 200.0, 3);
  detect::Detector detector;
  detector.SetMap(f.scene.map);
  const detect::DetectionResult r = detector.Detect(f.rendered.image);
  ASSERT_EQ(r.landmarks.size(), 1u);
  EXPECT_EQ(r.second_look_landmarks, 0);
}

// The frame with a Gaussian blob of `peak_dn` and `sigma_px` added at `at_grid`, a point
// of the landmark's grid in pitches ((0,0) the cell (0,0), (3,3) the cell (3,3)).
cv::Mat WithBlob(const sim::RenderedFrame& frame, const Eigen::Vector2d& at_grid, double peak_dn,
                 double sigma_px) {
  const sim::LandmarkTruth& t = frame.landmarks.front();
  const Eigen::Vector2d origin = t.cells_px[BitIndex({0, 0})];
  const Eigen::Vector2d x = t.cells_px[BitIndex({1, 0})] - origin,
                        y = t.cells_px[BitIndex({0, 1})] - origin;
  const Eigen::Vector2d at = origin + at_grid.x() * x + at_grid.y() * y;
  cv::Mat image;
  frame.image.convertTo(image, CV_32F);
  for (int v = static_cast<int>(at.y()) - 4; v <= static_cast<int>(at.y()) + 4; ++v)
    for (int u = static_cast<int>(at.x()) - 4; u <= static_cast<int>(at.x()) + 4; ++u)
      image.at<float>(v, u) += static_cast<float>(
          peak_dn * std::exp(-((u - at.x()) * (u - at.x()) + (v - at.y()) * (v - at.y())) /
                             (2 * sigma_px * sigma_px)));
  cv::Mat out;
  image.convertTo(out, CV_8U);
  return out;
}

// A speck as bright as a dot, beside the grid: 0.65 pitch left of the grid's edge,
// between the cells (0, 1) and (0, 2) (0.8 pitch from each, so that it stays a blob).
cv::Mat WithSpeck(const sim::RenderedFrame& frame) {
  return WithBlob(frame, {-0.65, 1.5}, 250.0, 1.2);
}

// An ID of at least `min_dots` dots whose cells (1,0) and (2,0) are both empty.
int IdWithEmptyTopMiddle(int min_dots) {
  for (int id : AllValidIds()) {
    const std::uint16_t pattern = EncodePattern(id, false);
    const std::uint16_t top_middle = (1u << BitIndex({1, 0})) | (1u << BitIndex({2, 0}));
    if (!(pattern & top_middle) && std::bitset<16>(pattern).count() >= std::size_t(min_dots))
      return id;
  }
  return 0;
}

TEST(ForeignBlob, ASpeckBesideALandmarkIsToleratedWhereTheMapConfirmsIt) {
  // An ID with two data dots or more: a landmark of one data dot gets no such benefit.
  int id = 0;
  for (int candidate : AllValidIds()) {
    if (std::bitset<16>(EncodePattern(candidate, false)).count() >= 6) {
      id = candidate;
      break;
    }
  }
  ASSERT_NE(id, 0);
  const Frame f = RenderLandmark(id, 200.0, 5);
  ASSERT_TRUE(f.rendered.landmarks.front().fully_visible);
  const sim::LandmarkTruth& truth = f.rendered.landmarks.front();
  const cv::Mat speck = WithSpeck(f.rendered);
  detect::Detector with_map, without_map;
  with_map.SetMap(f.scene.map);
  ASSERT_NE(Find(with_map.Detect(f.rendered.image), truth), nullptr);
  EXPECT_NE(Find(with_map.Detect(speck), truth), nullptr);
  EXPECT_EQ(Find(without_map.Detect(speck), truth), nullptr)
      << "without a map, a blob beside the grid still rejects it";
  // Tolerance 0: the same speck rejects the landmark with the map too.
  detect::DetectorOptions strict;
  strict.grid.max_foreign_blobs = 0;
  strict.second_look.enabled = false;
  detect::Detector strict_detector(strict);
  strict_detector.SetMap(f.scene.map);
  EXPECT_EQ(Find(strict_detector.Detect(speck), truth), nullptr);
}

bool Rejected(const detect::DetectionResult& r, const sim::LandmarkTruth& t, const char* reason) {
  for (const auto& x : r.rejected)
    if (std::string(x.reason) == reason && (x.center_px - t.center_px).norm() < t.pitch_px)
      return true;
  return false;
}

// The speck the map tolerates may lie between the cells, where it lights the point
// between four of them: that light is the speck's, not a lamp's. Midway between the
// cells (1,0), (2,0), (1,1) and (2,1), the first two empty.
TEST(ForeignBlob, TheToleratedSpeckBetweenTheCellsIsNotLightBetweenThem) {
  const int id = IdWithEmptyTopMiddle(6);
  ASSERT_NE(id, 0);
  const int counted = ForEachVisibleView(
      id, 31, 40, [&](const Frame& f, const sim::LandmarkTruth& truth, std::uint64_t seed) {
        const cv::Mat speck = WithBlob(f.rendered, {1.5, 0.5}, 250.0, 1.2);
        detect::Detector with_map, without_map;
        with_map.SetMap(f.scene.map);
        EXPECT_NE(Find(with_map.Detect(speck), truth), nullptr) << "seed " << seed;
        EXPECT_EQ(Find(without_map.Detect(speck), truth), nullptr) << "seed " << seed;
      });
  EXPECT_GE(counted, 6);
}

// A speck on the landmark (midway between the cells (1,0), (2,0), (1,1) and (2,1)) and
// one beside it, past the board's edge (0.65 pitch left of the grid): each is counted
// apart, and the map tolerates one of each. Without a map, with two specks beside it, or
// with max_foreign_blobs at 0, the landmark is rejected. (Counted together, the two had
// rejected it: found in clutter_glow, where specks are dense.)
TEST(ForeignBlob, ASpeckOnTheLandmarkAndOneBesideItAreCountedApart) {
  const int id = IdWithEmptyTopMiddle(6);
  ASSERT_NE(id, 0);
  detect::DetectorOptions strict;
  strict.grid.max_foreign_blobs = 0;
  strict.second_look.enabled = false;
  const int counted = ForEachVisibleView(
      id, 31, 40, [&](const Frame& f, const sim::LandmarkTruth& truth, std::uint64_t seed) {
        sim::RenderedFrame on_and_beside = f.rendered;
        on_and_beside.image = WithBlob(f.rendered, {1.5, 0.5}, 250.0, 1.2);
        on_and_beside.image = WithSpeck(on_and_beside);
        sim::RenderedFrame two_beside = f.rendered;
        two_beside.image = WithSpeck(f.rendered);
        two_beside.image = WithBlob(two_beside, {3.65, 1.5}, 250.0, 1.2);
        detect::Detector with_map, without_map, strict_detector(strict);
        with_map.SetMap(f.scene.map);
        strict_detector.SetMap(f.scene.map);
        EXPECT_NE(Find(with_map.Detect(on_and_beside.image), truth), nullptr) << "seed " << seed;
        EXPECT_EQ(Find(without_map.Detect(on_and_beside.image), truth), nullptr) << "seed " << seed;
        EXPECT_EQ(Find(strict_detector.Detect(on_and_beside.image), truth), nullptr)
            << "seed " << seed;
        EXPECT_EQ(Find(with_map.Detect(two_beside.image), truth), nullptr) << "seed " << seed;
      });
  EXPECT_GE(counted, 6);
}

// Stage 9c: a speck on the landmark, midway between its empty cells (1,0) and (2,0),
// about a sixth as heavy as a dot: too faint to be one of its dots (below min_relative_flux),
// so the grid fit does not see it, and neither do the cell and between-cell checks
// (half a pitch from each). It still rejects the landmark without a map, and with the
// map's tolerance of one speck set to 0; the map tolerates one. A blob lighter than
// min_foreign_weight_fraction of a dot is noise and rejects nothing.
TEST(BlobsOnLandmark, AFaintSpeckBetweenTheCellsRejectsTheLandmark) {
  const int id = IdWithEmptyTopMiddle(6);
  ASSERT_NE(id, 0);
  const int counted = ForEachVisibleView(
      id, 11, 20, [&](const Frame& f, const sim::LandmarkTruth& truth, std::uint64_t seed) {
        const cv::Mat speck = WithBlob(f.rendered, {1.5, 0.0}, 100.0, 0.8);
        const cv::Mat noise = WithBlob(f.rendered, {1.5, 0.0}, 60.0, 0.5);
        detect::Detector without_map, with_map;
        with_map.SetMap(f.scene.map);
        detect::DetectorOptions strict;
        strict.grid.max_foreign_blobs = 0;
        detect::Detector strict_map(strict);
        strict_map.SetMap(f.scene.map);
        ASSERT_NE(Find(without_map.Detect(f.rendered.image), truth), nullptr) << "seed " << seed;
        const detect::DetectionResult r = without_map.Detect(speck);
        EXPECT_EQ(Find(r, truth), nullptr) << "seed " << seed;
        EXPECT_TRUE(Rejected(r, truth, "a blob on the landmark")) << "seed " << seed;
        EXPECT_EQ(Find(strict_map.Detect(speck), truth), nullptr) << "seed " << seed;
        EXPECT_NE(Find(with_map.Detect(speck), truth), nullptr) << "seed " << seed;
        EXPECT_NE(Find(without_map.Detect(noise), truth), nullptr) << "seed " << seed;
        // Blind to blobs up to a dot's weight, the stage lets the speck through.
        detect::DetectorOptions blind;
        blind.grid.min_foreign_weight_fraction = 1.0;
        EXPECT_NE(Find(detect::Detector(blind).Detect(speck), truth), nullptr) << "seed " << seed;
      });
  EXPECT_GE(counted, 6);
}

// An ID of 6 dots or more with `cell` empty whose reading with `cell` lit is another
// valid ID (returned in lit_id); 0 when there is none.
int IdWhoseCellReadsBothWays(Cell cell, int* lit_id) {
  for (int candidate : AllValidIds()) {
    const std::uint16_t pattern = EncodePattern(candidate, false);
    const std::uint16_t bit = static_cast<std::uint16_t>(1u << BitIndex(cell));
    const DecodeResult lit = DecodePattern(pattern | bit, false);
    if (!(pattern & bit) && std::bitset<16>(pattern).count() >= 6 &&
        lit.status == DecodeStatus::kOk) {
      *lit_id = lit.id;
      return candidate;
    }
  }
  return 0;
}

// The map `map` with a second landmark of `id`, 5 m away.
LandmarkMap WithLandmark(LandmarkMap map, int id) {
  MapLandmark other = map.landmarks.front();
  other.id = id;
  other.x_m += 5.0;
  map.landmarks.push_back(other);
  return map;
}

// One data cell neither lit nor empty (a dot there at 35 % of the others): without a
// map the candidate is rejected; the map reads the cell when exactly one of the two
// readings is one of its landmarks, and only of a grid that needs no other tolerance.
TEST(UncertainCell, TheMapReadsOneUncertainDataCell) {
  int lit_id = 0;
  const int id = IdWhoseCellReadsBothWays({1, 0}, &lit_id);
  ASSERT_NE(id, 0);
  const int counted = ForEachVisibleView(
      id, 21, 30, [&](const Frame& f, const sim::LandmarkTruth& truth, std::uint64_t seed) {
        // The same view of the ID with (1,0) lit, blended in at 35 %: that dot at 35 % of
        // the others' flux, between absent_fraction (0.2) and present_fraction (0.5).
        const Frame lit = RenderLandmark(lit_id, 200.0, seed);
        cv::Mat dim;
        cv::addWeighted(f.rendered.image, 0.65, lit.rendered.image, 0.35, 0.0, dim);
        detect::Detector without_map, with_map, with_both;
        with_map.SetMap(f.scene.map);
        with_both.SetMap(WithLandmark(f.scene.map, lit_id));
        ASSERT_NE(Find(with_map.Detect(f.rendered.image), truth), nullptr) << "seed " << seed;
        const detect::DetectionResult r = without_map.Detect(dim);
        EXPECT_EQ(Find(r, truth), nullptr) << "seed " << seed;
        EXPECT_TRUE(Rejected(r, truth, "uncertain cell")) << "seed " << seed;
        EXPECT_NE(Find(with_map.Detect(dim), truth), nullptr) << "seed " << seed;
        const detect::DetectionResult two = with_both.Detect(dim);
        EXPECT_EQ(two.landmarks.size(), 0u) << "seed " << seed << ": both readings are in the map";
        EXPECT_TRUE(Rejected(two, truth, "uncertain cell")) << "seed " << seed;
      });
  EXPECT_GE(counted, 6);
}

// Faint light in the orientation cell (0,3) (a blob of a third of a dot's flux: a speck,
// or a glow's ripple at a dim corner): between absent_fraction and present_fraction, it
// is uncertain. The orientation cell lit is no landmark, so the map can read it only
// empty: with the map the landmark is found, as one allowance; without a map it is
// rejected as uncertain, and lit as bright as a dot, rejected with the map too.
TEST(UncertainCell, TheMapReadsTheOrientationCellEmpty) {
  // 40 DN is below absent_fraction here, 80 DN above present_fraction.
  constexpr double kFaintPeakDn = 60.0;
  int id = 0;
  for (int candidate : AllValidIds())
    if (!id && std::bitset<16>(EncodePattern(candidate, false)).count() >= 6) id = candidate;
  ASSERT_NE(id, 0);
  const int counted = ForEachVisibleView(
      id, 21, 30, [&](const Frame& f, const sim::LandmarkTruth& truth, std::uint64_t seed) {
        const cv::Mat faint = WithBlob(f.rendered, {0.0, 3.0}, kFaintPeakDn, 1.2);
        const cv::Mat lit = WithBlob(f.rendered, {0.0, 3.0}, 250.0, 1.2);
        detect::Detector without_map, with_map;
        with_map.SetMap(f.scene.map);
        const detect::DetectionResult r = without_map.Detect(faint);
        EXPECT_EQ(Find(r, truth), nullptr) << "seed " << seed;
        EXPECT_TRUE(Rejected(r, truth, "uncertain cell")) << "seed " << seed;
        EXPECT_NE(Find(with_map.Detect(faint), truth), nullptr) << "seed " << seed;
        EXPECT_EQ(Find(with_map.Detect(lit), truth), nullptr) << "seed " << seed;
      });
  EXPECT_GE(counted, 6);
}

// A speck as bright as a dot 0.38 pitch above the empty cell (1,0): farther from it than
// the cell tolerance (0.3), so the grid fit sees a foreign blob, and inside the cell's
// window, so the cell check sees light there. That light may be the speck's alone: the
// cell is uncertain and the map reads it, as one allowance (the speck and its cell).
// Without a map, with a map that holds both readings, and below min_speck_cell_pitch_px,
// the landmark is rejected.
TEST(ForeignBlob, ASpeckBesideAnEmptyCellLeavesItForTheMapToRead) {
  int lit_id = 0;
  const int id = IdWhoseCellReadsBothWays({1, 0}, &lit_id);
  ASSERT_NE(id, 0);
  detect::DetectorOptions no_speck_cells;
  no_speck_cells.cells.min_speck_cell_pitch_px = 100.0;
  const int counted = ForEachVisibleView(
      id, 41, 50, [&](const Frame& f, const sim::LandmarkTruth& truth, std::uint64_t seed) {
        const cv::Mat speck = WithBlob(f.rendered, {1.0, -0.38}, 250.0, 1.2);
        detect::Detector without_map, with_map, with_both, off(no_speck_cells);
        with_map.SetMap(f.scene.map);
        with_both.SetMap(WithLandmark(f.scene.map, lit_id));
        off.SetMap(f.scene.map);
        EXPECT_NE(Find(with_map.Detect(speck), truth), nullptr) << "seed " << seed;
        EXPECT_EQ(Find(without_map.Detect(speck), truth), nullptr) << "seed " << seed;
        EXPECT_EQ(Find(with_both.Detect(speck), truth), nullptr) << "seed " << seed;
        EXPECT_EQ(Find(off.Detect(speck), truth), nullptr) << "seed " << seed;
      });
  EXPECT_GE(counted, 6);
}

// A wide speck on a dot: that cell holds two to four times a dot's flux. Without a map
// the landmark is rejected ("dots of unequal brightness"); with the map a reference so
// lit is read lit, and a data cell so lit is uncertain (a speck alone could light it) for
// the map to read. With max_fraction_with_speck at max_fraction, rejected with the map.
TEST(Overbright, ACellWithADotAndASpeckIsReadWhereTheMapConfirmsIt) {
  int lit_id = 0;
  const int id = IdWhoseCellReadsBothWays({1, 0}, &lit_id);
  ASSERT_NE(id, 0);
  // A data cell that is lit: (2,2) or the first lit data cell.
  const std::uint16_t pattern = EncodePattern(id, false);
  Cell data{-1, -1};
  for (int k = 0; k < kCellCount && data.x < 0; ++k)
    if ((pattern & (1u << k)) && !((1u << k) & kCornerMask)) data = CellOfBit(k);
  ASSERT_GE(data.x, 0);
  detect::DetectorOptions no_allowance;
  no_allowance.cells.max_fraction_with_speck = no_allowance.cells.max_fraction;
  detect::CellCheckOptions bad;
  bad.max_fraction_with_speck = 0.5 * bad.max_fraction;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("max_fraction_with_speck"), std::string::npos);
  bad = {};
  bad.min_speck_cell_pitch_px = -1.0;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("min_speck_cell_pitch_px"), std::string::npos);
  int counted = 0;
  for (std::uint64_t seed = 51; seed <= 60; ++seed) {
    const Frame f = RenderLandmark(id, 100.0, seed);
    const sim::LandmarkTruth& truth = f.rendered.landmarks.front();
    if (!truth.fully_visible) continue;
    ++counted;
    detect::Detector without_map, with_map, strict(no_allowance);
    with_map.SetMap(f.scene.map);
    strict.SetMap(f.scene.map);
    ASSERT_NE(Find(without_map.Detect(f.rendered.image), truth), nullptr) << "seed " << seed;
    for (const Cell cell : {Cell{0, 0}, data}) {
      const cv::Mat speck = WithBlob(f.rendered, {cell.x, cell.y}, 100.0, 2.0);
      const detect::DetectionResult without = without_map.Detect(speck);
      EXPECT_EQ(Find(without, truth), nullptr) << "seed " << seed << " cell " << cell.x;
      // A reference must be lit: too bright; a data cell: lit or not, uncertain.
      const bool reference = cell.x == 0 && cell.y == 0;
      EXPECT_TRUE(
          Rejected(without, truth, reference ? "dots of unequal brightness" : "uncertain cell"))
          << "seed " << seed;
      EXPECT_NE(Find(with_map.Detect(speck), truth), nullptr)
          << "seed " << seed << " cell " << cell.x;
      EXPECT_EQ(Find(strict.Detect(speck), truth), nullptr)
          << "seed " << seed << " cell " << cell.x;
    }
  }
  EXPECT_GE(counted, 6);
}

// Compressed to 0.75 along one axis: past min_axis_ratio (0.8), found only where the map
// confirms the ID (of a landmark of min_dots_for_map_tolerances, 6, dots or more); 0.85
// is found either way, 0.6 neither way (past min_axis_ratio_known_id, 0.65).
TEST(Compression, PastMinAxisRatioOnlyWhereTheMapConfirmsTheId) {
  const detect::DetectorOptions defaults;
  std::vector<int> ids;
  for (int id : AllValidIds())
    if (std::bitset<16>(EncodePattern(id, false)).count() >=
        static_cast<std::size_t>(defaults.min_dots_for_map_tolerances))
      ids.push_back(id);
  int counted = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const int id = ids[(seed * 131) % ids.size()];
    for (double compression : {0.85, 0.75, 0.6}) {
      const Frame f = RenderLandmark(id, 200.0, seed, compression);
      const sim::LandmarkTruth& truth = f.rendered.landmarks.front();
      if (!truth.fully_visible) continue;
      ++counted;
      detect::Detector with_map, without_map;
      with_map.SetMap(f.scene.map);
      const detect::DetectionResult with = with_map.Detect(f.rendered.image),
                                    without = without_map.Detect(f.rendered.image);
      const bool found_with = Find(with, truth), found_without = Find(without, truth);
      EXPECT_EQ(found_with, compression > defaults.reference.min_axis_ratio_known_id)
          << "seed " << seed << " compression " << compression;
      EXPECT_EQ(found_without, compression > defaults.reference.min_axis_ratio)
          << "seed " << seed << " compression " << compression;
      if (compression == 0.75) {
        EXPECT_TRUE(Rejected(without, truth, "compressed along one axis")) << "seed " << seed;
      }
    }
  }
  EXPECT_GE(counted, 12);
}

// Shot noise: a glow's tiles get a level that grows with their background.
TEST(Threshold, NoiseTermGrowsWithTheBackgroundWhenAsked) {
  cv::Mat image(240, 320, CV_8U, cv::Scalar(10));
  cv::randn(image, 10, 2);
  cv::Mat glow = image(cv::Rect(160, 0, 160, 240));
  glow += cv::Scalar(110);
  image.at<std::uint8_t>(100, 40) = 250;   // a bright pixel makes its tile active, dark
  image.at<std::uint8_t>(100, 240) = 250;  // and in the glow
  detect::ThresholdOptions options;
  options.min_contrast_fraction = 0.01;
  const detect::ThresholdResult plain = detect::ComputeThreshold(image, options);
  options.noise_grows_with_background = true;
  const detect::ThresholdResult shot = detect::ComputeThreshold(image, options);
  const int dark_plain = plain.TileLevel(40, 100), dark_shot = shot.TileLevel(40, 100);
  const int glow_plain = plain.TileLevel(240, 100), glow_shot = shot.TileLevel(240, 100);
  EXPECT_EQ(dark_plain, dark_shot);
  EXPECT_GT(glow_shot - glow_plain, 10) << glow_plain << " vs " << glow_shot;
}

// A glow's flank: at a low contrast the slope's bright side of every tile passes the
// level, unless the level covers the climb to the tile's edge. Flat tiles are unchanged.
TEST(Threshold, TheLevelCoversABackgroundSlopeWhenAsked) {
  cv::Mat image(240, 320, CV_32F);
  for (int v = 0; v < image.rows; ++v)
    image.row(v).setTo(cv::Scalar(10.0 + 1.5 * std::clamp(v - 64, 0, 128)));
  cv::Mat noise(image.size(), CV_32F);
  cv::randn(noise, 0, 0.8);  // 8 x the noise is the contrast floor's 6.4 DN
  image += noise;
  image.convertTo(image, CV_8U);
  detect::ThresholdOptions options;
  options.min_contrast_fraction = 0.025;
  const auto bright_on_the_flank = [&](const detect::ThresholdResult& t) {
    int count = 0;
    for (int v = 64; v < 192; ++v)
      for (int u = 0; u < image.cols; ++u)
        count += image.at<std::uint8_t>(v, u) >= t.TileLevel(u, v);
    return count;
  };
  options.level_follows_background_slope = false;
  const detect::ThresholdResult plain = detect::ComputeThreshold(image, options);
  options.level_covers_background_slope = true;
  const detect::ThresholdResult covered = detect::ComputeThreshold(image, options);
  std::printf("pixels over the level on the flank: %d, covering the slope %d\n",
              bright_on_the_flank(plain), bright_on_the_flank(covered));
  EXPECT_GT(bright_on_the_flank(plain), 500);
  EXPECT_EQ(bright_on_the_flank(covered), 0);
  EXPECT_EQ(plain.TileLevel(100, 10), covered.TileLevel(100, 10));    // flat, dark
  EXPECT_EQ(plain.TileLevel(100, 230), covered.TileLevel(100, 230));  // flat, bright
}

// A glow's flank, 3 DN a pixel: 24 DN from a tile's centre to its edge, more than the
// contrast. A flat level leaves the flank's bright side of every tile over it; the level
// that follows the slope leaves none, and is lower by as much on the dark side, where a
// faint dot would be. The edge of a sunlight patch (a step) is no plane, nor a staircase
// whose tile medians lie on one: flat levels.
TEST(Threshold, TheLevelFollowsAGlowsFlankButNotAStep) {
  cv::Mat ramp(240, 320, CV_32F);
  for (int v = 0; v < ramp.rows; ++v)
    ramp.row(v).setTo(cv::Scalar(10.0 + 3.0 * std::clamp(v - 48, 0, 64)));
  cv::Mat noise(ramp.size(), CV_32F), image;
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 2.0);
  cv::Mat(ramp + noise).convertTo(image, CV_8U);
  detect::ThresholdOptions options;
  const detect::ThresholdResult followed = detect::ComputeThreshold(image, options);
  options.level_follows_background_slope = false;
  const detect::ThresholdResult flat = detect::ComputeThreshold(image, options);
  // Rows 64-95: tiles whose 3 x 3 neighbourhood lies on the flank.
  int over_flat = 0, over_followed = 0;
  for (int v = 64; v < 96; ++v) {
    for (int u = 16; u < image.cols - 16; ++u) {
      over_flat += image.at<std::uint8_t>(v, u) >= flat.LevelAt(u, v);
      over_followed += image.at<std::uint8_t>(v, u) >= followed.LevelAt(u, v);
    }
  }
  std::printf("flank pixels over the level: flat %d, following the slope %d\n", over_flat,
              over_followed);
  EXPECT_GT(over_flat, 200);
  EXPECT_LT(over_followed, 10);
  const int tile_index = (72 / 16) * followed.tiles_x + 100 / 16;  // tile rows 64-79
  ASSERT_TRUE(followed.Sloped(tile_index));
  EXPECT_NEAR(followed.tile_slope_v_dn[tile_index], 3.0, 0.3);
  EXPECT_NEAR(followed.tile_slope_u_dn[tile_index], 0.0, 0.3);
  EXPECT_NEAR(followed.LevelAt(100, 64), followed.TileLevel(100, 64) - 3.0 * 7.5, 2.0);
  EXPECT_NEAR(followed.LevelAt(100, 79), followed.TileLevel(100, 79) + 3.0 * 7.5, 2.0);
  // The plane passes through the tile's sample median, rows 2, 6, 10 and 14: the upper
  // middle one, 2.5 rows below the centre, is 7.5 DN up the slope.
  EXPECT_NEAR(followed.BackgroundAt(100, 64), 10.0 + 3.0 * (16 + 2.5), 3.0);
  EXPECT_FALSE(flat.Sloped(tile_index));

  cv::Mat step(240, 320, CV_8U, cv::Scalar(10));
  step(cv::Rect(0, 120, 320, 120)).setTo(cv::Scalar(130));
  cv::Mat step_noise(step.size(), CV_8U);
  rng.fill(step_noise, cv::RNG::UNIFORM, 0, 6);  // 0-5 DN
  step += step_noise;
  step.at<std::uint8_t>(10, 10) = 250;  // every tile active
  options.level_follows_background_slope = true;
  const detect::ThresholdResult at_step = detect::ComputeThreshold(step, options);
  for (int i = 0; i < at_step.tiles_x * at_step.tiles_y; ++i)
    EXPECT_FALSE(at_step.Sloped(i)) << "tile " << i;

  // A staircase of flat tile rows, 48 DN a step: the tile medians lie on a plane of 3 DN a
  // pixel, but no tile's own pixels do.
  cv::Mat stairs(240, 320, CV_8U);
  for (int v = 0; v < stairs.rows; ++v)
    stairs.row(v).setTo(cv::Scalar(10 + 48 * std::clamp(v / 16 - 3, 0, 4)));
  cv::Mat stairs_noise(stairs.size(), CV_8U);
  rng.fill(stairs_noise, cv::RNG::UNIFORM, 0, 6);
  stairs += stairs_noise;
  stairs.at<std::uint8_t>(10, 10) = 250;
  const detect::ThresholdResult on_stairs = detect::ComputeThreshold(stairs, options);
  for (int i = 0; i < on_stairs.tiles_x * on_stairs.tiles_y; ++i)
    EXPECT_FALSE(on_stairs.Sloped(i)) << "tile " << i;
  options.slope_max_samples_off = 16;  // without the tile's own samples checked
  int planes = 0;
  const detect::ThresholdResult unchecked = detect::ComputeThreshold(stairs, options);
  for (int i = 0; i < unchecked.tiles_x * unchecked.tiles_y; ++i) planes += unchecked.Sloped(i);
  EXPECT_GT(planes, 10);
}

// A dot on the flank: weighed above the background's plane, its centroid is where it is
// drawn; above a flat background the flank's bright side pulls it.
TEST(Threshold, ADotOnAFlankIsWeighedAboveTheBackgroundsPlane) {
  cv::Mat image(240, 320, CV_32F);
  for (int v = 0; v < image.rows; ++v)
    image.row(v).setTo(cv::Scalar(10.0 + 3.0 * std::clamp(v - 48, 0, 64)));
  const Eigen::Vector2d dot(100.3, 70.6);
  test::AddGaussianDot(image, dot, 90.0, 1.3);
  image.convertTo(image, CV_8U);
  image.at<std::uint8_t>(200, 300) = 255;  // the dark ceiling's tiles active too
  const auto centroid_error = [&](bool follow) {
    detect::ThresholdOptions options;
    options.level_follows_background_slope = follow;
    const detect::ThresholdResult t = detect::ComputeThreshold(image, options);
    const detect::BlobResult blobs = detect::ExtractBlobs(image, t, detect::BlobOptions{});
    double best = 1e9;
    for (const detect::Blob& b : blobs.blobs) best = std::min(best, (b.centroid_px - dot).norm());
    return best;
  };
  const double followed = centroid_error(true), flat = centroid_error(false);
  std::printf("dot centroid error on the flank: %.3f px on the plane, %.3f px flat\n", followed,
              flat);
  EXPECT_LT(followed, 0.05);
  EXPECT_GT(flat, 2.0 * followed);
}

// A smoothed image's noise is the frame's times the kernel's gain: given, not measured.
TEST(Threshold, AKnownNoiseIsUsedAsGiven) {
  cv::Mat image(240, 320, CV_8U);
  cv::randn(image, 20, 3);
  detect::ThresholdOptions options;
  EXPECT_NEAR(detect::ComputeThreshold(image, options).noise_dn, 3.0, 0.4);
  EXPECT_DOUBLE_EQ(detect::ComputeThreshold(image, options, 1.25).noise_dn, 1.25);
}

}  // namespace
}  // namespace zenith
