// The landmark detector: image in, decoded landmarks out.
//
// Stages, one file each under core/detect/, in the order Detect runs them:
//   threshold.cpp            level from the local background and the noise
//   blobs.cpp                run-length extraction, union-find labelling, statistics,
//                            re-threshold inside oversize and touching blobs
//   blob_filter.cpp          size, spread and elongation tests
//   grouping.cpp             single-linkage groups of dots
//   reference_search.cpp     the reference triples
//   grid_decode.cpp          grid fit and the dots' assignment to cells
//   cell_check.cpp           every cell measured in the image
//   id_matching.cpp          the pattern's ID, against the map
//   light_between_cells.cpp  dark between the cells
//   isolation.cpp            no lattice around the grid
//   blobs_on_landmark.cpp    no other blob of the frame on the landmark (specks, lamps)
//   centroid_refinement.cpp  sub-pixel dots, the landmark's centre and yaw
//   second_look.cpp          half resolution and smoothed, where dots were left over
// and, on request (CheckPredicted, from the localizer's predicted search):
//   predicted_cells.cpp      a landmark of the map at the cells a pose predicts
// with photometry.cpp (ring medians, disc fluxes, centroids) under the last four, and
// detector.cpp the orchestrator (and the competition of candidates for shared dots).
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "zenith/camera_model/camera_model.hpp"
#include "zenith/detect/blob_filter.hpp"
#include "zenith/detect/blobs.hpp"
#include "zenith/detect/detection.hpp"
#include "zenith/detect/grid_decode.hpp"
#include "zenith/detect/grouping.hpp"
#include "zenith/detect/reference_search.hpp"
#include "zenith/detect/threshold.hpp"
#include "zenith/landmark/codec.hpp"
#include "zenith/landmark/landmark_map.hpp"
#include "zenith/landmark/landmark_type.hpp"

namespace zenith::detect {

struct CentroidOptions {
  // Re-measure each accepted dot in a window around it, background-subtracted, instead
  // of over the thresholded pixels only; removes the truncation bias of small dots.
  bool refine = true;
  // Window radius as a fraction of the landmark pitch (capped by the dot size).
  double window_pitch_fraction = 0.45;
  int iterations = 2;

  bool IsValid(std::string* why) const;
};

// The final word on every cell comes from the image itself: the background-subtracted
// flux in a window at the cell centre the grid predicts, relative to the reference
// dots' median flux. This catches dots the threshold missed (small, dim ones) and specks
// that passed for dots.
struct CellCheckOptions {
  // Window radius at each cell, in pitches. Smaller is faster; the dot must stay inside.
  double window_pitch_fraction = 0.45;
  double present_fraction = 0.5;  // at or above: a dot
  // At or below: empty. A cell in between is uncertain: the candidate is rejected, unless
  // it is the only one, a data cell or the orientation cell, and the map reads it (stage
  // 8): of the two readings exactly one a landmark of the map with
  // min_dots_for_map_tolerances dots or more (the orientation cell can only read empty).
  double absent_fraction = 0.2;
  // Dots of one landmark are alike; a cell brighter than this is a lamp fragment or a
  // glint, and a set of random specks rarely stays within the band.
  double max_fraction = 2.0;
  // One cell up to this bright (a dot with a speck on it) is tolerated where the map
  // confirms the ID, as one of its allowances: a reference reads lit, a data cell
  // uncertain (the speck alone, or a dot with it).
  double max_fraction_with_speck = 4.0;
  // A data cell with no dot but the grid's one foreign blob beside its centre (0.3-0.5
  // pitch off) is uncertain, for the map to read, from this shorter-axis pitch up; below
  // it such a blob is as likely a dot of a grid fitted a little wrong, and it lights the
  // cell as measured. (At 3.3 px, in rational_110 without its calibration, a grid through
  // a wrong triple took a dot of its landmark for such a speck and read another mapped ID.)
  // Where the cell measures lit and that reading is the map's, no allowance is counted.
  double min_speck_cell_pitch_px = 4.5;
  // Light at the points between four cells above this fraction rejects the candidate
  // (lamp edges and sunlight). Looser than absent_fraction: at small pitches the tails
  // of four blurred dots meet there.
  double between_fraction = 0.35;
  // At most this many of the 20 places one pitch outside the grid hold a dot-like light
  // (present_fraction to max_fraction of the references): more is a window of a lattice
  // (a keyboard, a lit perforated panel), which passes every other test.
  int max_dots_around = 2;

  bool IsValid(std::string* why) const;
};

// Where dots were seen that no landmark took, the frame is searched again at half
// resolution (2 x 2 pixels averaged: half the noise), with the landmarks found masked.
// Dots too faint for the full-resolution level, at the edge of the illuminator's beam,
// come out there. The noise term of the level (noise_k) is kept; the contrast floor,
// which the noise term guards at half resolution, is lowered.
struct SecondLookOptions {
  bool enabled = true;
  int min_orphan_dots = 3;  // dots of one group outside every landmark found, to look again
  double min_contrast_fraction = 0.025;  // of full scale, for the half-resolution level
  // A landmark found there needs this many dots: three specks and a fourth, faint ones
  // made plausible by the lower level, pass for a landmark of one data dot.
  int min_dots = 5;
  int max_group_size = 32;  // larger groups at the second look's level are clutter
  // The smoothed look at full resolution, for landmarks of 4-8 px pitch too faint for the
  // first level: a 3 x 3 Gaussian of this sigma (about the radius of a dot at 4 px pitch)
  // scales the noise by 0.40 and keeps such dots apart. 0: no smoothed look.
  double smoothing_sigma_px = 0.8;
  // Of the map's allowances (DetectorOptions::min_dots_for_map_tolerances), a landmark
  // found by the second look takes at most this many: at its level the dots are weaker
  // evidence. (Two, a wide lens's corner compressed without its calibration and one of
  // its dots taken for a speck, read six dots of a landmark as another ID of the map.)
  int max_allowances = 1;

  bool IsValid(std::string* why) const;
};

// Stage 12 (CheckPredicted): a landmark of the map confirmed at the cells a pose
// predicts, by photometry alone: every dot of its pattern re-centred near its cell and
// bright, every empty cell dark, the dots on one grid (grid.max_fit_sigma).
struct PredictedCellOptions {
  double min_pitch_px = 3.0;  // the shorter axis's; smaller landmarks are not read
  // A dot re-centred farther than this from its predicted cell, in pitches: the pose does
  // not hold for the landmark (or the landmark has moved).
  double max_offset_pitches = 0.35;
  // In standard deviations of a disc's flux in the image's noise (its pixels' and its
  // ring median's): each dot at least min_dot_sigma, the dots together (their summed
  // flux) at least min_landmark_sigma, and an empty cell at most max_empty_sigma, or
  // cells.absent_fraction of the dots' median flux if that is more. One empty cell may be
  // lit, a speck on it, on a landmark of min_dots_for_map_tolerances dots or more.
  double min_dot_sigma = 3.0;
  double min_landmark_sigma = 10.0;
  double max_empty_sigma = 3.0;
  int iterations = 3;  // re-centring steps from the prediction

  bool IsValid(std::string* why) const;
};

// A landmark of the map where a pose puts it in the image.
struct PredictedLandmark {
  int id = 0;
  std::string type_name;
  LandmarkType type;
  std::array<Eigen::Vector2d, kCellCount> cell_px;  // cell centres in bit order, as captured
};

// What CheckPredicted found: the landmark, or why it is not there.
struct PredictedCheck {
  std::optional<Detection> detection;
  const char* reason = nullptr;  // static text, set when there is no detection
};

struct DetectorOptions {
  ThresholdOptions threshold;
  BlobOptions blobs;
  BlobFilterOptions filter;
  GroupingOptions grouping;
  ReferenceSearchOptions reference;
  GridOptions grid;
  CentroidOptions centroid;
  CellCheckOptions cells;
  SecondLookOptions second_look;
  PredictedCellOptions predicted;
  // What the map's confirmation of an ID allows, a foreign blob beside the grid
  // (grid.max_foreign_blobs) and compression past reference.min_axis_ratio (down to
  // reference.min_axis_ratio_known_id), it allows only a landmark of at least this many
  // dots: three specks and a fourth make a landmark of one data dot, and a fifth beside
  // them passes for a speck, or a squeezed triangle of them for a lens's corner. At 5,
  // the texture of a photograph (OpenCV's aloeL.jpg inverted) held a landmark of 5 dots
  // at 4 px pitch compressed to 0.67.
  int min_dots_for_map_tolerances = 6;
  // How many of those allowances one landmark may take, 0-4 (the second look sets its own).
  int max_allowances = 4;

  bool IsValid(std::string* why) const;
};

struct DetectionResult {
  std::vector<Detection> landmarks;  // decoded and known (every valid ID without a map)
  std::vector<Detection> unknown;    // decoded, but not in the map
  struct Rejection {
    Eigen::Vector2d center_px;
    const char* reason;  // static text
  };
  // Reference triples that did not make a landmark (and, through the localizer's
  // LocalizeFrame, the map's landmarks its predicted search did not find).
  std::vector<Rejection> rejected;
  struct DotCandidate {
    Eigen::Vector2d center_px;  // blob centroid, image pixels as captured
    double diameter_px;         // equivalent diameter
  };
  std::vector<DotCandidate> dot_candidates;  // the blobs that passed the size and shape filter
  ThresholdResult threshold;
  int blob_count = 0;  // before filtering
  int dot_count = 0;   // after filtering
  int group_count = 0;
  int reference_triples = 0;  // grid fits tried
  // Reference triples past ReferenceSearchOptions::max_triples_per_dot, not fitted: the
  // largest of a group that holds several landmarks (close LED boards) or a lattice.
  int triples_over_budget = 0;
  // Of landmarks and unknown, found by the second look (half resolution or smoothed).
  int second_look_landmarks = 0;
  bool overflow = false;  // too many bright runs: the frame was not searched
};

class Detector {
 public:
  // Throws InputError naming the option when options are not valid.
  explicit Detector(DetectorOptions options = {});

  // Undistort dot positions before fitting grids. The image size must then match.
  void SetCamera(std::optional<CameraModel> camera);
  // With a map, only its IDs (with their types) are landmarks; others are `unknown`.
  void SetMap(std::optional<LandmarkMap> map);
  // The type used to decode without a map (default: "default", not mirrored).
  void SetDefaultType(const std::string& name, const LandmarkType& type);

  // image: CV_8UC1 or CV_16UC1. Throws InputError for another format, or when the
  // image size differs from the camera model's.
  DetectionResult Detect(const cv::Mat& image) const;

  // Stage 12: the landmark at the cells `predicted` gives (through this detector's
  // camera model when it has one), in an image of noise `noise_dn` (Detect's
  // threshold.noise_dn). Throws InputError as Detect does.
  PredictedCheck CheckPredicted(const cv::Mat& image, const PredictedLandmark& predicted,
                                double noise_dn) const;

  const DetectorOptions& options() const { return options_; }

 private:
  DetectorOptions options_;
  std::optional<CameraModel> camera_;
  std::optional<LandmarkMap> map_;
  std::string default_type_name_ = "default";
  LandmarkType default_type_;
  // options_.grouping, its link reaching across the widest-spaced type in use.
  GroupingOptions grouping_;
  // The detectors of the second look, at half resolution and smoothed (null when off).
  std::shared_ptr<const Detector> half_resolution_look_, smoothed_look_;
  void UpdateGrouping();
  // Throws InputError for an image Detect does not take.
  void CheckImage(const cv::Mat& image) const;
  // The stages 1-10 through camera_ (may be unset); counts in `leftover_groups` (when
  // given) the groups with min_orphan_dots or more that no landmark took. known_noise_dn:
  // as ComputeThreshold's.
  DetectionResult DetectOnce(const cv::Mat& image, int* leftover_groups,
                             double known_noise_dn = 0.0) const;
  // The landmarks of a second look not among `found`, appended to `result`.
  void AddSecondLook(const DetectionResult& look, const std::vector<const Detection*>& found,
                     const cv::Rect* half_resolution_region, DetectionResult& result) const;
};

}  // namespace zenith::detect
