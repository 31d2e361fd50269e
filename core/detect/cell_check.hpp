// Detection stage 7: every cell of a fitted grid measured in the image, which has the
// final word: background-subtracted flux in a window at each cell (the dot's blob where
// there is one, the grid's prediction otherwise) against the references' median flux.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "candidate.hpp"

namespace zenith::detect {

// Sizes the windows (window_pitch_px, cell_radius) and measures the cells (cell_px,
// cell_background, reference_flux, pattern, and uncertain: one data cell neither lit
// nor empty, which only the map can read). `captured_px`: the blobs' centroids as
// captured; `reference_diameter_px`: the reference blobs' median equivalent diameter.
// Returns why the candidate is no landmark, nullptr when every cell is clear.
const char* CheckCells(const cv::Mat& image, const FittingGeometry& geometry,
                       const std::vector<Eigen::Vector2d>& captured_px,
                       double reference_diameter_px, const CellCheckOptions& options,
                       Candidate& candidate);

}  // namespace zenith::detect
