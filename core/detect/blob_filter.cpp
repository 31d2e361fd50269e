// Stage 3: size, spread (the seed paper's variance test) and elongation.
#include "zenith/detect/blob_filter.hpp"

namespace zenith::detect {

bool BlobFilterOptions::IsValid(std::string* why) const {
  auto fail = [why](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (min_area_px < 1 || max_area_px < min_area_px)
    return fail("need 1 <= min_area_px <= max_area_px");
  if (shape_min_area_px < 1) return fail("shape_min_area_px must be >= 1");
  if (!(max_spread_ratio >= 1.0)) return fail("max_spread_ratio must be >= 1 (a disc is 1)");
  if (!(max_elongation >= 1.0)) return fail("max_elongation must be >= 1 (a disc is 1)");
  return true;
}

BlobVerdict Classify(const Blob& blob, const BlobFilterOptions& o) {
  if (blob.area_px < o.min_area_px) return BlobVerdict::kTooSmall;
  if (blob.area_px > o.max_area_px) return BlobVerdict::kTooLarge;
  if (blob.area_px >= o.shape_min_area_px) {
    if (blob.SpreadRatio() > o.max_spread_ratio) return BlobVerdict::kTooSpread;
    if (blob.Elongation() > o.max_elongation) return BlobVerdict::kTooElongated;
  }
  return BlobVerdict::kKept;
}

std::vector<int> FilterBlobs(const std::vector<Blob>& blobs, const BlobFilterOptions& options) {
  std::vector<int> kept;
  for (int i = 0; i < static_cast<int>(blobs.size()); ++i) {
    if (Classify(blobs[i], options) == BlobVerdict::kKept) kept.push_back(i);
  }
  return kept;
}

}  // namespace zenith::detect
