// Detection stage 9b: a landmark stands alone. One pitch outside its outer cells, where
// a lattice of bright things (the keys of a keyboard, a perforated panel lit from
// behind, an array of LEDs) would continue, at most a few places are as bright as its
// dots; a 4 x 4 window of such a lattice passes every other test.
#pragma once

#include <opencv2/core.hpp>

#include "candidate.hpp"

namespace zenith::detect {

// After the light between the cells. Returns why the candidate is no landmark, nullptr
// when it stands alone.
const char* CheckIsolation(const cv::Mat& image, const FittingGeometry& geometry,
                           const Candidate& candidate, const CellCheckOptions& options);

}  // namespace zenith::detect
