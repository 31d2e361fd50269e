// Detection stage 6: fit the 4 x 4 grid through a reference triple, check every cell,
// read the pattern. Rejects dots off the grid, two dots in one cell, a lit orientation
// cell and grids partly outside the image.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "zenith/detect/reference_search.hpp"

namespace zenith::detect {

struct GridOptions {
  // A dot belongs to a cell when within this many pitches of the cell centre.
  double cell_tolerance = 0.3;
  // A group blob within this many pitches outside the outer cells, or inside the grid
  // but in no cell, is foreign to the grid: a dot of another grid (the triple is not a
  // landmark's references), or a speck, a glint or a lamp fragment beside a landmark.
  // Past the board's edge (half a pitch outside the outer cells) it is beside the
  // landmark, not on it: counted apart (GridFit::blobs_beside), up to max_foreign_blobs
  // of each, tolerated only where the map confirms the ID.
  double off_grid_margin = 0.7;
  // More foreign blobs than this reject the candidate. Up to this many are allowed only
  // when the map confirms the landmark's ID (the detector checks that, and
  // DetectorOptions::min_dots_for_map_tolerances); without a map any foreign blob
  // rejects it. A triple that is not a landmark's references leaves several of the
  // landmark's dots off its grid; a speck beside a landmark is one blob.
  int max_foreign_blobs = 1;
  // The detector also counts every other blob of the frame on the landmark (stage 9c,
  // blobs_on_landmark): a faint speck between the cells, one too small to join the group,
  // a lamp beside the grid. Blobs lighter than this fraction of the reference dots'
  // median blob weight there are noise, and ignored.
  double min_foreign_weight_fraction = 0.1;
  // Every cell centre must lie this many pitches inside the image, so that an empty
  // cell is known to be empty.
  double border_margin = 0.25;
  // Blobs fainter than this fraction of the reference dots' median flux are not dots of
  // this landmark (noise at a sunlight edge, a faint speck) and are ignored.
  double min_relative_flux = 0.4;
  // The dots' scatter about their cells, per degree of freedom of the affine fit
  // (sqrt(sum of squared distances / (2 n - 6)) for n dots), at most this many pitches.
  // Real landmarks measure under 0.06 through every lens simulated; a few specks that
  // happen to fall near the cells of some grid scatter more, and with four or five dots
  // the per-dot tolerance alone would pass them.
  double max_fit_sigma = 0.1;

  bool IsValid(std::string* why) const;
};

enum class GridVerdict {
  kOk,
  kDegenerate,    // no homography through the dots
  kDotOffGrid,    // more than max_foreign_blobs near the landmark but in no cell
  kCellConflict,  // two dots in one cell
  kOutsideImage,  // a cell centre outside the image
  kBadPattern,    // orientation cell lit or no data dot
  kPoorFit,       // the dots scatter about their cells more than max_fit_sigma
};
const char* ToString(GridVerdict verdict);

struct GridFit {
  GridVerdict verdict = GridVerdict::kDegenerate;
  std::uint16_t pattern = 0;          // bit k set when cell k holds a dot
  std::array<int, 16> dot_of_cell{};  // index into points, -1 for empty cells
  Eigen::Matrix3d H_image_grid = Eigen::Matrix3d::Identity();  // grid (x, y) -> image
  double pitch_px = 0.0;
  double rms_cells = 0.0;  // RMS distance of the dots from their cell centres, pitches
  int foreign_blobs = 0;   // group blobs near the grid but in no cell (at most the limit)
  int foreign_blob = -1;   // the first of them, an index into points; -1 when none
  Eigen::Vector2d foreign_blob_grid = Eigen::Vector2d::Zero();  // its grid coordinates
  // Group blobs past the board's edge (half a pitch outside the outer cells) but within
  // the margin: beside the landmark, not on it (at most the limit).
  int blobs_beside = 0;
};

// The bit index of the cell whose centre lies within tolerance_pitches of q (grid
// coordinates, pitches), or -1 when none does; *distance2 is q's squared distance from
// the nearest cell centre (in [-0.5, 3.5) on both axes) when there is one.
int CellHolding(const Eigen::Vector2d& q, double tolerance_pitches, double* distance2 = nullptr);

// Whether q (grid coordinates, pitches) lies past the board's edge, half a pitch outside
// the outer cells: beside the landmark, not on it.
inline bool BesideTheBoard(const Eigen::Vector2d& q) {
  return q.x() < -0.5 || q.x() > 3.5 || q.y() < -0.5 || q.y() > 3.5;
}

// Tells whether all `count` points of the fitting geometry lie at least margin_px inside
// the image (one call for a grid's 16 cell centres).
using InsideImageFn =
    std::function<bool(const Eigen::Vector2d* points, int count, double margin_px)>;

// points: blob centroids in the geometry used for fitting (ideal pixels when a camera
// model is known, raw pixels otherwise); flux: their summed brightness above background;
// group: indices into them, sorted by the points' v (y), so that each fit looks only at
// the points beside its grid.
GridFit FitGrid(const std::vector<Eigen::Vector2d>& points, const std::vector<double>& flux,
                const std::vector<int>& group, const ReferenceTriple& triple,
                const GridOptions& options, const InsideImageFn& inside_image);

}  // namespace zenith::detect
