// Detection stage 2: bright blobs by run-length extraction and union-find labelling,
// with their statistics (pixel count, intensity-weighted sub-pixel centroid, second
// moments). A blob too large to be a dot is thresholded again inside itself at a level
// above its own median, so dots on a patch of sunlight are not lost in the patch.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "zenith/detect/threshold.hpp"

namespace zenith::detect {

struct Blob {
  int area_px = 0;
  double weight = 0.0;  // sum of (value - background) over the pixels
  Eigen::Vector2d centroid_px = Eigen::Vector2d::Zero();  // intensity-weighted
  // Unweighted second central moments of the pixel coordinates (px^2).
  double var_u = 0.0, var_v = 0.0, cov_uv = 0.0;
  int u_min = 0, u_max = 0, v_min = 0, v_max = 0;  // bounding box, inclusive
  double max_dn = 0.0;
  bool split = false;  // came from re-thresholding a larger blob

  // (var_u + var_v) * 2 pi / area: 1 for a filled disc, larger for spread-out shapes.
  double SpreadRatio() const;
  // sqrt of the ratio of the moment ellipse's axes: 1 for a disc.
  double Elongation() const;
  double EquivalentDiameterPx() const;
};

struct BlobOptions {
  // Blobs larger than this are re-thresholded inside themselves (once).
  int split_min_area_px = 600;
  // ... at their median plus this fraction of full scale.
  double split_contrast_fraction = 0.12;
  // Small blobs that are not disc-shaped (elongation above this, from
  // reseparate_min_area_px on) are thresholded again inside themselves, halfway from
  // their tile's level to their maximum: two blurred dots of a small landmark that touch
  // at a level near the noise come apart there. Where that leaves one part (a dot
  // touching a speck twice as bright: only the speck reaches halfway), a quarter of the
  // way. When that gives two blobs or more, they replace the one; when it gives one
  // disc-shaped blob, a dot that grew into the bright side of its background (a glow's
  // flank or a sunlight patch's edge over the tile's level), that one replaces it.
  double reseparate_min_elongation = 1.5;
  int reseparate_min_area_px = 4;
  // Above this many runs the frame is not a landmark image (a bright wall, a lens
  // cover off): extraction stops and the frame gives no blobs.
  int max_runs = 200000;

  bool IsValid(std::string* why) const;
};

struct BlobResult {
  std::vector<Blob> blobs;
  int runs = 0;
  bool overflow = false;  // max_runs exceeded
};

// Pixels at or above their tile's level (see ThresholdResult) are bright; blob weights
// are measured above the tile's background.
BlobResult ExtractBlobs(const cv::Mat& image, const ThresholdResult& threshold,
                        const BlobOptions& options);

}  // namespace zenith::detect
