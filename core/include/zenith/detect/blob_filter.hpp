// Detection stage 3: drop blobs of the wrong size or shape (the seed paper's pixel-count
// and variance tests).
#pragma once

#include <string>
#include <vector>

#include "zenith/detect/blobs.hpp"

namespace zenith::detect {

struct BlobFilterOptions {
  int min_area_px = 1;     // tiny dots may cross the threshold in one pixel; the cell check decides
  int max_area_px = 2500;  // a dot of ~56 px diameter; lamps are larger
  // Shape tests apply from this area on; smaller blobs are too coarse to have a shape.
  int shape_min_area_px = 12;
  double max_spread_ratio = 1.8;  // 1 for a disc; a thin tube is far above
  double max_elongation = 2.5;    // a dot seen at 60 degrees off-axis is 2:1

  bool IsValid(std::string* why) const;
};

enum class BlobVerdict { kKept, kTooSmall, kTooLarge, kTooSpread, kTooElongated };

BlobVerdict Classify(const Blob& blob, const BlobFilterOptions& options);
// Indices of the blobs that pass.
std::vector<int> FilterBlobs(const std::vector<Blob>& blobs, const BlobFilterOptions& options);

}  // namespace zenith::detect
