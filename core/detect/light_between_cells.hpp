// Detection stage 9: between its cells a landmark is dark. Light at the nine points where
// four cells meet is a lamp's edge or a patch of sun that a grid happened to fit.
#pragma once

#include <opencv2/core.hpp>

#include "candidate.hpp"

namespace zenith::detect {

// After the cell check. Returns why the candidate is no landmark, nullptr when dark.
const char* CheckLightBetweenCells(const cv::Mat& image, const FittingGeometry& geometry,
                                   const Candidate& candidate, const CellCheckOptions& options);

}  // namespace zenith::detect
