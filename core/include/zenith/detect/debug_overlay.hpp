// The commissioning view of one frame: what the detector saw and decided, drawn over the
// image, so that a person setting up a real ceiling sees why a landmark is missed.
#pragma once

#include <opencv2/core.hpp>

#include "zenith/detect/detector.hpp"

namespace zenith::detect {

// A colour (BGR, 8-bit) copy of `image` (8 or 16 bit, grey), contrast-stretched so that
// dim dots show, scaled up for frames narrower than 1024 px, with:
//   every dot-like blob: a yellow circle of its equivalent diameter;
//   every accepted landmark: its dots in green, its +X axis red and +Y axis green from
//     the centre, and its ID; unknown IDs (decoded, not in the map) in orange;
//   every rejected candidate: a red cross at its reference corner and the reason.
// Each distinct reason is drawn once per place (the same candidate is often tried from
// several triples).
cv::Mat DrawDebugOverlay(const cv::Mat& image, const DetectionResult& result);

}  // namespace zenith::detect
