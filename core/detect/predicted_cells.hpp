// Detection stage 12, run on request (Detector::CheckPredicted) and not by Detect: a
// landmark of the map confirmed at the cells a pose predicts for it, by photometry alone.
// No blob, group or reference triple is needed, so dots too faint for the frame's level
// (a wide lens's corners under the illuminator's fall-off) and a grid beside a speck are
// read all the same. The map gives the pattern: every dot must be there, every empty cell
// dark, and the dots re-centred in the image must lie on one grid near the prediction.
#pragma once

#include <array>
#include <cstdint>
#include <opencv2/core.hpp>

#include "candidate.hpp"
#include "zenith/detect/detector.hpp"

namespace zenith::detect {

// Fills `detection` (dots, centre, yaw, pitch, residual, the dots' measured standard
// deviation; not the ID or type) and returns
// nullptr when the landmark is there; otherwise returns why not ("predicted: ..."). `pattern`: the
// cells that hold dots (EncodePattern); `dot_diameter_pitches`: the type's dot diameter over its
// pitch; `noise_dn`: the image noise (ThresholdResult::noise_dn); one empty cell may be lit (a
// speck on it) on a landmark of `min_dots_for_speck` dots or more.
const char* CheckPredictedCells(const cv::Mat& image, const FittingGeometry& geometry,
                                const std::array<Eigen::Vector2d, kCellCount>& cell_px,
                                std::uint16_t pattern, double dot_diameter_pitches, double noise_dn,
                                const PredictedCellOptions& options, const CellCheckOptions& cells,
                                const GridOptions& grid, int min_dots_for_speck,
                                Detection& detection);

}  // namespace zenith::detect
