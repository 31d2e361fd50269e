// Detection stage 9: between its cells a landmark is dark. Light at the nine points where
// four cells meet is a lamp's edge or a patch of sun that a grid happened to fit.
#pragma once

#include <opencv2/core.hpp>

#include "candidate.hpp"

namespace zenith::detect {

// After the cell check. Returns why the candidate is no landmark, nullptr when dark.
// `tolerated_blob_grid`: a speck on the landmark that the map tolerates (the detector
// decides), in grid coordinates, whose own light does not count at the points within
// kToleratedBlobReach pitches of it.
constexpr double kToleratedBlobReach = 0.75;
const char* CheckLightBetweenCells(const cv::Mat& image, const FittingGeometry& geometry,
                                   const Candidate& candidate, const CellCheckOptions& options,
                                   const Eigen::Vector2d* tolerated_blob_grid = nullptr);

}  // namespace zenith::detect
