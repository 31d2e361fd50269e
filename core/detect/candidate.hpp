// A landmark candidate as it passes through the detector's later stages (cell check, ID
// matching, light between cells, centroid refinement), and the geometry they share.
// Private to core/detect.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>

#include "zenith/camera_model/camera_model.hpp"
#include "zenith/detect/detector.hpp"
#include "zenith/detect/grid_decode.hpp"

namespace zenith::detect {

// Dots are fitted in ideal pixels when a camera model is known (undistorted), in captured
// pixels otherwise; the image is measured in captured pixels.
struct FittingGeometry {
  const CameraModel* camera = nullptr;

  Eigen::Vector2d ToCaptured(const Eigen::Vector2d& fitting_px) const {
    if (!camera) return fitting_px;
    return camera->NormalizedToPixel(camera->Distort(camera->PixelToNormalized(fitting_px)));
  }
  Eigen::Vector2d ToFitting(const Eigen::Vector2d& captured_px) const {
    return camera ? camera->UndistortPixel(captured_px) : captured_px;
  }
  // The captured image's pitch along the grid's shorter axis at its centre: a lens (or a
  // view without its calibration) compresses one axis more than the other.
  double ShorterAxisPitch(const Eigen::Matrix3d& H_image_grid) const;
};

struct Candidate {
  GridFit fit;                // the grid through its reference triple (grid_decode)
  double reference_area = 0;  // of the parallelogram on the reference legs, fitting px^2
  // The map's allowances the reading needs: a speck on it, a speck beside it, an uncertain
  // cell, compression.
  int allowances = 0;
  // Set by the cell check.
  double window_pitch_px = 0;         // the shorter axis's pitch, captured pixels
  std::uint16_t pattern = 0;          // the cells lit, as measured in the image
  std::uint16_t uncertain = 0;        // a data cell neither lit nor empty (at most one)
  bool uncertain_from_speck = false;  // that cell holds the grid's foreign blob, no dot
  bool speck_cell_lit = false;        // and measured lit (at or above present_fraction)
  std::uint16_t overbright = 0;       // a cell above max_fraction (at most one; uncertain if data)
  std::array<Eigen::Vector2d, 16> cell_px;  // captured pixels: dot or predicted centre
  // The cells' ring medians at the pixels nearest to cell_px, with rings of cell_radius.
  std::array<std::optional<int>, 16> cell_background;
  double cell_radius = 0;
  double reference_flux = 0;  // median of the three reference cells' fluxes
  // Set by ID matching.
  Detection detection;
  bool known = false;  // in the map (always without one)
};

}  // namespace zenith::detect
