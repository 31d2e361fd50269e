// The pipeline: every stage in order, each in its own file; here only the order, the
// blobs' two geometries (captured and fitting) and the competition between candidates
// that claim the same dots.
#include "zenith/detect/detector.hpp"

#include <algorithm>
#include <array>
#include <bitset>
#include <cmath>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <utility>

#include "simd.hpp"
#if defined(ZENITH_SSE2)
#include <emmintrin.h>
#endif

#include "zenith/geometry/homography.hpp"
#include "zenith/io/error.hpp"

#include "blobs_on_landmark.hpp"
#include "candidate.hpp"
#include "cell_check.hpp"
#include "centroid_refinement.hpp"
#include "id_matching.hpp"
#include "isolation.hpp"
#include "light_between_cells.hpp"
#include "median_network.hpp"
#include "predicted_cells.hpp"
#include "second_look.hpp"

namespace zenith::detect {

bool SecondLookOptions::IsValid(std::string* why) const {
  if (!(min_orphan_dots >= 1 && min_dots >= 4 && min_dots <= 16 && max_group_size >= 16 &&
        min_contrast_fraction > 0.0 && min_contrast_fraction < 1.0 && max_allowances >= 0 &&
        max_allowances <= 4 &&
        (smoothing_sigma_px == 0.0 || (smoothing_sigma_px >= 0.5 && smoothing_sigma_px <= 1.5)))) {
    if (why)
      *why =
          "need min_orphan_dots >= 1, min_dots in [4, 16], max_group_size >= 16, "
          "min_contrast_fraction in (0, 1), max_allowances in [0, 4], smoothing_sigma_px 0 or in "
          "[0.5, 1.5]";
    return false;
  }
  return true;
}

bool DetectorOptions::IsValid(std::string* why) const {
  std::string reason;
  const auto check = [&](bool ok, const char* stage) {
    if (!ok && why) *why = std::string(stage) + ": " + reason;
    return ok;
  };
  if (!(min_dots_for_map_tolerances >= 4 && min_dots_for_map_tolerances <= 16)) {
    if (why) *why = "min_dots_for_map_tolerances must be in [4, 16]";
    return false;
  }
  if (!(max_allowances >= 0 && max_allowances <= 4)) {
    if (why) *why = "max_allowances must be in [0, 4]";
    return false;
  }
  return check(threshold.IsValid(&reason), "threshold") && check(blobs.IsValid(&reason), "blobs") &&
         check(filter.IsValid(&reason), "filter") && check(grouping.IsValid(&reason), "grouping") &&
         check(reference.IsValid(&reason), "reference") && check(grid.IsValid(&reason), "grid") &&
         check(centroid.IsValid(&reason), "centroid") && check(cells.IsValid(&reason), "cells") &&
         check(second_look.IsValid(&reason), "second_look") &&
         check(predicted.IsValid(&reason), "predicted");
}

Detector::Detector(DetectorOptions options) : options_(std::move(options)) {
  std::string why;
  if (!options_.IsValid(&why)) throw InputError("detector options: " + why);
  UpdateGrouping();
}

void Detector::SetCamera(std::optional<CameraModel> camera) {
  camera_ = std::move(camera);
  UpdateGrouping();
}
void Detector::SetMap(std::optional<LandmarkMap> map) {
  map_ = std::move(map);
  UpdateGrouping();
}
void Detector::SetDefaultType(const std::string& name, const LandmarkType& type) {
  default_type_name_ = name;
  default_type_ = type;
  UpdateGrouping();
}

// A landmark's dots are at most 3 pitches from a neighbour (the references, when every
// data dot between them is missing): in dot diameters, 3 pitch / dot of its type, with a
// fifth to spare. LED boards (80 mm pitch, 10 mm LEDs) need 29, printed sheets 9. Dots
// are grouped where they are undistorted while their diameters are measured as captured,
// so with a camera model the reach grows by the lens's largest local magnification.
void Detector::UpdateGrouping() {
  grouping_ = options_.grouping;
  double ratio = default_type_.pitch_m / std::max(1e-6, default_type_.dot_diameter_m);
  if (map_) {
    for (const auto& l : map_->landmarks) {
      if (const LandmarkType* t = map_->FindType(l.type))
        ratio = std::max(ratio, t->pitch_m / std::max(1e-6, t->dot_diameter_m));
    }
  }
  double magnification = 1.0;
  if (camera_ && camera_->HasDistortion()) {
    // The undistortion's local scale on a 16 x 12 grid over the image, both axes.
    constexpr double kStep = 0.5;
    for (int j = 0; j <= 12; ++j) {
      for (int i = 0; i <= 16; ++i) {
        const Eigen::Vector2d p((camera_->width_px - 1) * i / 16.0,
                                (camera_->height_px - 1) * j / 12.0);
        const Eigen::Vector2d q = camera_->UndistortPixel(p);
        for (const Eigen::Vector2d& step : {Eigen::Vector2d(kStep, 0), Eigen::Vector2d(0, kStep)})
          magnification =
              std::max(magnification, (camera_->UndistortPixel(p + step) - q).norm() / kStep);
      }
    }
  }
  grouping_.link_factor = std::max(grouping_.link_factor, 3.6 * ratio) * magnification;

  half_resolution_look_.reset();
  smoothed_look_.reset();
  if (!options_.second_look.enabled) return;
  // The second look's detectors: the lower level, which grows with the background's shot
  // noise and covers its slopes (a glow's flank at that level is blobs along its bright
  // side), and smaller groups (at that level a sun patch's edge can make a group of
  // hundreds, whose triples would cost milliseconds).
  DetectorOptions look_options = options_;
  look_options.second_look.enabled = false;
  look_options.max_allowances = options_.second_look.max_allowances;
  look_options.threshold.min_contrast_fraction = options_.second_look.min_contrast_fraction;
  look_options.threshold.noise_grows_with_background = true;
  look_options.threshold.level_covers_background_slope = true;
  look_options.threshold.level_follows_background_slope = false;
  look_options.grouping.max_group_size =
      std::min(look_options.grouping.max_group_size, options_.second_look.max_group_size);
  const auto make_look = [&](std::optional<CameraModel> camera) {
    auto look = std::make_shared<Detector>(look_options);
    look->default_type_name_ = default_type_name_;
    look->default_type_ = default_type_;
    look->map_ = map_;
    look->camera_ = std::move(camera);
    look->UpdateGrouping();
    return look;
  };
  std::optional<CameraModel> half_camera;
  if (camera_)
    half_camera = HalfResolutionCamera(
        *camera_, cv::Rect(0, 0, camera_->width_px & ~1, camera_->height_px & ~1));
  half_resolution_look_ = make_look(half_camera);
  if (options_.second_look.smoothing_sigma_px > 0.0) smoothed_look_ = make_look(camera_);
}

namespace {

// Of two readings of the same dots, both known to the map (or neither) and spanning
// alike: +1 when a needs fewer of the map's allowances than b and holds at least as many
// dots (a triangle of a few dots and a speck needs none), -1 the other way, 0 neither.
int FewerAllowances(const Candidate& a, const Candidate& b) {
  const auto dots = [](const Candidate& c) { return std::bitset<16>(c.pattern).count(); };
  if (a.allowances < b.allowances && dots(a) >= dots(b)) return 1;
  if (b.allowances < a.allowances && dots(b) >= dots(a)) return -1;
  return 0;
}

// Candidates that claim a common dot compete. With a map, a landmark it holds beats one
// it does not (a triangle of the landmark's dots and a speck decodes to some other ID).
// Otherwise, a landmark's references span its whole grid, 3 x 3 pitches: the largest
// area any right triangle of its own dots has. A triangle of the same dots that also
// passed spans less and gives way; where neither spans clearly more (kClearlyLarger),
// the one needing fewer allowances with as many dots stands, or both are ambiguous.
// Returns, per candidate, why it is out (nullptr: it stands).
std::vector<const char*> ResolveSharedDots(const std::vector<Candidate>& candidates,
                                           std::size_t dot_count) {
  constexpr double kClearlyLarger = 1.2;
  std::vector<int> claimant(dot_count, -1);  // the first candidate claiming each dot
  std::vector<bool> beaten(candidates.size(), false), tied(candidates.size(), false);
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    for (int g : candidates[i].fit.dot_of_cell) {
      if (g < 0) continue;
      if (claimant[g] < 0) {
        claimant[g] = static_cast<int>(i);
        continue;
      }
      const std::size_t j = static_cast<std::size_t>(claimant[g]);
      if (j == i) continue;
      const double area_i = candidates[i].reference_area, area_j = candidates[j].reference_area;
      if (candidates[i].known != candidates[j].known) {
        // One of them is a landmark the map holds, the other a triangle of the same dots
        // (perhaps with a speck) whose ID the map does not hold: the map decides.
        if (candidates[i].known) {
          beaten[j] = true;
          claimant[g] = static_cast<int>(i);
        } else {
          beaten[i] = true;
        }
      } else if (area_i > kClearlyLarger * area_j) {
        beaten[j] = true;
        claimant[g] = static_cast<int>(i);
      } else if (area_j > kClearlyLarger * area_i) {
        beaten[i] = true;
      } else if (const int better = FewerAllowances(candidates[i], candidates[j]); better != 0) {
        if (better > 0) {
          beaten[j] = true;
          claimant[g] = static_cast<int>(i);
        } else {
          beaten[i] = true;
        }
      } else {
        tied[i] = tied[j] = true;
      }
    }
  }
  std::vector<const char*> out(candidates.size(), nullptr);
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (tied[i])
      out[i] = "ambiguous: shares dots";
    else if (beaten[i])
      out[i] = "smaller than a candidate sharing its dots";
  }
  return out;
}

}  // namespace

void Detector::CheckImage(const cv::Mat& image) const {
  if (image.channels() != 1 || (image.depth() != CV_8U && image.depth() != CV_16U)) {
    throw InputError("detector: expected an 8- or 16-bit single-channel image");
  }
  if (camera_ && (camera_->width_px != image.cols || camera_->height_px != image.rows)) {
    throw InputError("calibration is for " + std::to_string(camera_->width_px) + "x" +
                     std::to_string(camera_->height_px) + " images, the image is " +
                     std::to_string(image.cols) + "x" + std::to_string(image.rows));
  }
}

PredictedCheck Detector::CheckPredicted(const cv::Mat& image, const PredictedLandmark& predicted,
                                        double noise_dn) const {
  if (image.empty()) return {std::nullopt, "predicted: empty image"};
  CheckImage(image);
  if (!IsValidId(predicted.id)) return {std::nullopt, "predicted: not a valid ID"};
  const FittingGeometry geometry{camera_ ? &*camera_ : nullptr};
  Detection d;
  if (const char* why = CheckPredictedCells(
          image, geometry, predicted.cell_px, EncodePattern(predicted.id, predicted.type.mirrored),
          predicted.type.dot_diameter_m / predicted.type.pitch_m, noise_dn, options_.predicted,
          options_.cells, options_.grid, options_.min_dots_for_map_tolerances, d))
    return {std::nullopt, why};
  d.id = predicted.id;
  d.type = predicted.type_name;
  return {std::move(d), nullptr};
}

DetectionResult Detector::Detect(const cv::Mat& image) const {
  if (image.empty()) return {};
  CheckImage(image);
  int leftover_groups = 0;
  DetectionResult result = DetectOnce(image, half_resolution_look_ ? &leftover_groups : nullptr);
  if (leftover_groups == 0 || image.cols < 32 || image.rows < 32) return result;
  // 11: the second look, where groups of dots made no landmark: the whole frame (its
  // noise and background are measured where most of the frame is; a small region's own
  // statistics are too few), at half resolution, then smoothed at full resolution.
  const auto found_so_far = [&] {
    std::vector<const Detection*> found;
    for (const auto* list : {&result.landmarks, &result.unknown})
      for (const Detection& d : *list) found.push_back(&d);
    return found;
  };
  std::vector<const Detection*> found = found_so_far();
  const cv::Rect region(0, 0, image.cols & ~1, image.rows & ~1);
  // Each look sees the frame through its own camera model (the half resolution's, set
  // with the look).
  const DetectionResult half =
      half_resolution_look_->DetectOnce(HalfResolution(image, region, found), nullptr);
  AddSecondLook(half, found, &region, result);
  if (!smoothed_look_) return result;
  found = found_so_far();
  const double sigma_px = options_.second_look.smoothing_sigma_px;
  const DetectionResult smoothed =
      smoothed_look_->DetectOnce(Smoothed(image, sigma_px, found), nullptr,
                                 result.threshold.noise_dn * SmoothingNoiseGain(sigma_px));
  AddSecondLook(smoothed, found, nullptr, result);
  return result;
}

void Detector::AddSecondLook(const DetectionResult& look,
                             const std::vector<const Detection*>& found,
                             const cv::Rect* half_resolution_region,
                             DetectionResult& result) const {
  const auto already_found = [&](const Detection& d) {
    for (const Detection* f : found)
      if ((f->center_px - d.center_px).norm() < 2.0 * std::max(f->pitch_px, d.pitch_px))
        return true;
    return false;
  };
  std::vector<Detection> more_landmarks, more_unknown;
  for (const auto* list : {&look.landmarks, &look.unknown}) {
    for (const Detection& d : *list) {
      if (static_cast<int>(d.dots.size()) < options_.second_look.min_dots) continue;
      Detection full = half_resolution_region ? ToFullResolution(d, *half_resolution_region) : d;
      if (already_found(full)) continue;
      (list == &look.landmarks ? more_landmarks : more_unknown).push_back(std::move(full));
    }
  }
  result.second_look_landmarks += static_cast<int>(more_landmarks.size() + more_unknown.size());
  // found points into result's lists: append only after the comparisons.
  for (Detection& d : more_landmarks) result.landmarks.push_back(std::move(d));
  for (Detection& d : more_unknown) result.unknown.push_back(std::move(d));
}

DetectionResult Detector::DetectOnce(const cv::Mat& image, int* leftover_groups,
                                     double known_noise_dn) const {
  DetectionResult result;
  // 1-3: level, blobs, dot-like blobs.
  result.threshold = ComputeThreshold(image, options_.threshold, known_noise_dn);
  const BlobResult blobs = ExtractBlobs(image, result.threshold, options_.blobs);
  result.blob_count = static_cast<int>(blobs.blobs.size());
  result.overflow = blobs.overflow;
  if (blobs.overflow) return result;
  const std::vector<int> kept = FilterBlobs(blobs.blobs, options_.filter);
  result.dot_count = static_cast<int>(kept.size());
  const FittingGeometry geometry{camera_ ? &*camera_ : nullptr};
  std::vector<Eigen::Vector2d> captured(kept.size()), points(kept.size());
  std::vector<double> diameters(kept.size()), flux(kept.size());
  result.dot_candidates.reserve(kept.size());
  for (std::size_t i = 0; i < kept.size(); ++i) {
    const Blob& b = blobs.blobs[kept[i]];
    captured[i] = b.centroid_px;
    points[i] = geometry.ToFitting(b.centroid_px);
    diameters[i] = b.EquivalentDiameterPx();
    flux[i] = b.weight;
    result.dot_candidates.push_back({captured[i], diameters[i]});
  }
  const auto inside = [&](const Eigen::Vector2d* p, int count, double margin) {
    bool all = true;
    for (int i = 0; i < count; ++i) {
      const Eigen::Vector2d q = geometry.ToCaptured(p[i]);
      all = all && q.x() >= margin && q.y() >= margin && q.x() <= image.cols - 1 - margin &&
            q.y() <= image.rows - 1 - margin;
    }
    return all;
  };
  // 4: groups.
  auto groups = GroupBlobs(points, diameters, grouping_);
  for (auto& group : groups) {  // sorted by v for the grid fits
    std::sort(group.begin(), group.end(),
              [&](int a, int b) { return points[a].y() < points[b].y(); });
  }
  result.group_count = static_cast<int>(groups.size());
  // 5-9, per reference triple: grid, cells, ID, light between the cells.
  std::vector<Candidate> candidates;
  candidates.reserve(groups.size() + 4);
  result.rejected.reserve(4 * groups.size());
  for (const auto& group : groups) {
    const ReferenceTriples search =
        FindReferenceTriples(points, diameters, flux, group, options_.reference, grouping_,
                             {options_.grid.cell_tolerance, options_.grid.min_relative_flux});
    result.triples_over_budget += search.over_budget;
    result.reference_triples += static_cast<int>(search.triples.size());
    for (const ReferenceTriple& triple : search.triples) {
      Candidate c;
      // Without a map, compression past min_axis_ratio is rejected before the grid fit.
      const bool compressed = triple.axis_ratio < options_.reference.min_axis_ratio;
      const char* problem = compressed && !map_ ? "compressed along one axis" : nullptr;
      if (!problem) {
        c.fit = FitGrid(points, flux, group, triple, options_.grid, inside);
        if (c.fit.verdict != GridVerdict::kOk) problem = ToString(c.fit.verdict);
      }
      if (!problem) {
        problem =
            CheckCells(image, geometry, captured,
                       MedianOfThree(diameters[triple.a], diameters[triple.b], diameters[triple.c]),
                       options_.cells, c);
      }
      if (!problem)
        problem = MatchId(map_ ? &*map_ : nullptr, default_type_name_, default_type_, c);
      // The speck's cell read as it measured (lit) needs no allowance: the other reading
      // was tried only to make sure that it is not another landmark of the map.
      if (!problem && c.uncertain_from_speck && c.speck_cell_lit && (c.pattern & c.uncertain)) {
        c.uncertain = 0;
        c.uncertain_from_speck = false;
      }
      // A blob beside the grid (a speck), compression past min_axis_ratio (a wide lens's
      // corner without its calibration), a cell the image leaves uncertain and a cell
      // with a dot and a speck are tolerated only where the map confirms the ID of a
      // landmark with enough dots.
      const bool map_confirms = map_ && c.known &&
                                std::bitset<16>(c.pattern).count() >=
                                    static_cast<std::size_t>(options_.min_dots_for_map_tolerances);
      if (!problem && compressed && !map_confirms) problem = "compressed along one axis";
      // One tolerance at a time: the map reads an uncertain cell, or a cell holding a dot
      // and a speck, only of a grid that needs no other. A speck beside an empty cell is
      // one: the speck and the cell it leaves uncertain.
      const bool another_cell_uncertain = (c.uncertain & ~c.overbright) != 0;
      if (!problem && c.overbright &&
          (!map_confirms || compressed || c.fit.foreign_blobs > 0 || another_cell_uncertain))
        problem = "dots of unequal brightness";
      if (!problem && c.uncertain && !c.overbright &&
          (!map_confirms || compressed || (c.fit.foreign_blobs > 0 && !c.uncertain_from_speck)))
        problem = "uncertain cell";
      if (!problem && (c.fit.foreign_blobs > 0 || c.fit.blobs_beside > 0) && !map_confirms)
        problem = "dot off the grid";
      if (!problem) {
        // The speck the map tolerates lights the points between the cells beside it.
        const bool speck = c.fit.foreign_blobs > 0 && map_confirms;
        problem = CheckLightBetweenCells(image, geometry, c, options_.cells,
                                         speck ? &c.fit.foreign_blob_grid : nullptr);
      }
      if (!problem) problem = CheckIsolation(image, geometry, c, options_.cells);
      if (!problem) {
        // 9c: nothing else on the landmark; a lamp there is never tolerated.
        std::array<int, kCellCount> own_blob;
        for (int k = 0; k < kCellCount; ++k)
          own_blob[k] = c.fit.dot_of_cell[k] >= 0 ? kept[c.fit.dot_of_cell[k]] : -1;
        const double min_weight = options_.grid.min_foreign_weight_fraction *
                                  MedianOfThree(flux[triple.a], flux[triple.b], flux[triple.c]);
        const BlobsOnLandmark on = CountBlobsOnLandmark(blobs.blobs, own_blob, geometry, c,
                                                        options_.grid, options_.filter, min_weight);
        const int tolerated = map_confirms ? options_.grid.max_foreign_blobs : 0;
        if (on.other > 0 || on.dot_like > tolerated || on.dot_like_beside > tolerated)
          problem = "a blob on the landmark";
      }
      if (problem) {
        // At the centre the references imply: between A and C.
        result.rejected.push_back(
            {geometry.ToCaptured(0.5 * (points[triple.a] + points[triple.c])), problem});
        continue;
      }
      c.allowances = (c.uncertain != 0 || c.overbright != 0) + (c.fit.foreign_blobs > 0) +
                     (c.fit.blobs_beside > 0) + compressed;
      if (c.allowances > options_.max_allowances) {
        result.rejected.push_back({geometry.ToCaptured(0.5 * (points[triple.a] + points[triple.c])),
                                   "too many allowances"});
        continue;
      }
      const Eigen::Vector2d ab = points[triple.b] - points[triple.a],
                            bc = points[triple.c] - points[triple.b];
      c.reference_area = std::abs(ab.x() * bc.y() - ab.y() * bc.x());
      candidates.push_back(std::move(c));
    }
  }
  // Competition for shared dots, then 10: centroids, centre, yaw.
  const std::vector<const char*> out = ResolveSharedDots(candidates, points.size());
  CentroidRefiner refiner(image, geometry, diameters, options_.centroid);
  result.landmarks.reserve(candidates.size());
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    Candidate& c = candidates[i];
    if (out[i]) {
      result.rejected.push_back(
          {geometry.ToCaptured(ApplyHomography(c.fit.H_image_grid, {1.5, 1.5})), out[i]});
      continue;
    }
    (c.known ? result.landmarks : result.unknown).push_back(refiner.Refine(c));
  }
  if (leftover_groups) {
    // Groups with enough dots that no landmark took.
    std::vector<bool> taken(points.size(), false);
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      if (out[i]) continue;
      for (int g : candidates[i].fit.dot_of_cell)
        if (g >= 0) taken[g] = true;
    }
    for (const auto& group : groups) {
      const auto left = std::count_if(group.begin(), group.end(), [&](int g) { return !taken[g]; });
      *leftover_groups += left >= options_.second_look.min_orphan_dots;
    }
  }
  return result;
}

}  // namespace zenith::detect
