// Stage 6: grid through the references, every cell checked, the pattern read.
#include "zenith/detect/grid_decode.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "zenith/geometry/homography.hpp"
#include "zenith/landmark/codec.hpp"

#include "median_network.hpp"

namespace zenith::detect {

bool GridOptions::IsValid(std::string* why) const {
  auto fail = [why](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (!(cell_tolerance > 0.0 && cell_tolerance < 0.5))
    return fail("cell_tolerance must be in (0, 0.5) pitches");
  if (!(off_grid_margin >= 0.0)) return fail("off_grid_margin must be >= 0");
  if (!(border_margin >= 0.0)) return fail("border_margin must be >= 0");
  if (!(max_foreign_blobs >= 0)) return fail("max_foreign_blobs must be >= 0");
  if (!(min_foreign_weight_fraction >= 0.0 && min_foreign_weight_fraction <= 1.0))
    return fail("min_foreign_weight_fraction must be in [0, 1]");
  if (!(min_relative_flux >= 0.0 && min_relative_flux < 1.0))
    return fail("min_relative_flux must be in [0, 1)");
  if (!(max_fit_sigma > 0.0)) return fail("max_fit_sigma must be > 0");
  return true;
}

const char* ToString(GridVerdict verdict) {
  switch (verdict) {
    case GridVerdict::kOk:
      return "ok";
    case GridVerdict::kDegenerate:
      return "degenerate grid";
    case GridVerdict::kDotOffGrid:
      return "dot off the grid";
    case GridVerdict::kCellConflict:
      return "two dots in one cell";
    case GridVerdict::kOutsideImage:
      return "partly outside the image";
    case GridVerdict::kBadPattern:
      return "orientation cell lit";
    case GridVerdict::kPoorFit:
      return "dots scattered about their cells";
  }
  return "unknown";
}

namespace {

// The nearest whole number to q in [-0.5, 3.5), which holds the grid's cells, halves
// rounded up; -1 outside. (std::round differs at -0.5 only, half a pitch from cell 0:
// beyond the cell tolerance either way.)
inline int NearestCell(double q) { return q >= -0.5 && q < 3.5 ? static_cast<int>(q + 0.5) : -1; }

}  // namespace

int CellHolding(const Eigen::Vector2d& q, double tolerance_pitches, double* distance2) {
  const int cx = NearestCell(q.x()), cy = NearestCell(q.y());
  if (cx < 0 || cy < 0) return -1;
  const double d2 = (q.x() - cx) * (q.x() - cx) + (q.y() - cy) * (q.y() - cy);
  if (distance2) *distance2 = d2;
  return d2 <= tolerance_pitches * tolerance_pitches ? BitIndex({cx, cy}) : -1;
}

namespace {

// Assigns the group's points bright enough to be dots of this landmark (flux at least
// min_flux) to cells through the affine H (grid -> image). Returns the verdict.
GridVerdict Assign(const std::vector<Eigen::Vector2d>& points, const std::vector<double>& flux,
                   const std::vector<int>& group, double min_flux, const Eigen::Matrix3d& H,
                   const GridOptions& o, GridFit& fit) {
  // H is affine (last row 0, 0, 1), and so is its inverse: q = A^-1 (p - t).
  const Eigen::Matrix2d A_inv = H.topLeftCorner<2, 2>().inverse();
  if (!A_inv.allFinite()) return GridVerdict::kDegenerate;
  const Eigen::Vector2d t = H.topRightCorner<2, 1>();
  fit.dot_of_cell.fill(-1);
  fit.foreign_blobs = 0;
  fit.foreign_blob = -1;
  fit.blobs_beside = 0;
  std::array<double, 16> best2{};  // squared distances
  // Only points within the margin (or a cell's tolerance) of the grid count; the group is
  // sorted by v, so those lie in one run of it between the region's corners' v.
  const double r = std::max(o.off_grid_margin, o.cell_tolerance);
  double v_min = std::numeric_limits<double>::infinity(), v_max = -v_min;
  for (const double gx : {-r, 3 + r}) {
    for (const double gy : {-r, 3 + r}) {
      const double v = H(1, 0) * gx + H(1, 1) * gy + t.y();
      v_min = std::min(v_min, v);
      v_max = std::max(v_max, v);
    }
  }
  const auto first = std::lower_bound(group.begin(), group.end(), v_min,
                                      [&](int g, double v) { return points[g].y() < v; });
  for (auto it = first; it != group.end() && points[*it].y() <= v_max; ++it) {
    const int g = *it;
    if (!(flux[g] >= min_flux)) continue;
    const Eigen::Vector2d q = A_inv * (points[g] - t);
    double distance2 = 0.0;
    if (const int k = CellHolding(q, o.cell_tolerance, &distance2); k >= 0) {
      if (fit.dot_of_cell[k] >= 0) return GridVerdict::kCellConflict;
      fit.dot_of_cell[k] = g;
      best2[k] = distance2;
      continue;
    }
    const double m = o.off_grid_margin;
    if (q.x() >= -m && q.x() <= 3 + m && q.y() >= -m && q.y() <= 3 + m) {
      if (BesideTheBoard(q)) {
        if (++fit.blobs_beside > o.max_foreign_blobs) return GridVerdict::kDotOffGrid;
        continue;
      }
      if (fit.foreign_blob < 0) {
        fit.foreign_blob = g;
        fit.foreign_blob_grid = q;
      }
      if (++fit.foreign_blobs > o.max_foreign_blobs) return GridVerdict::kDotOffGrid;
    }
  }
  fit.pattern = 0;
  double sum_sq = 0.0;
  int count = 0;
  for (int k = 0; k < kCellCount; ++k) {
    if (fit.dot_of_cell[k] < 0) continue;
    fit.pattern |= static_cast<std::uint16_t>(1u << k);
    sum_sq += best2[k];
    ++count;
  }
  fit.rms_cells = count ? std::sqrt(sum_sq / count) : 0.0;
  if (count > 3 && sum_sq > o.max_fit_sigma * o.max_fit_sigma * (2 * count - 6))
    return GridVerdict::kPoorFit;
  return GridVerdict::kOk;
}

}  // namespace

GridFit FitGrid(const std::vector<Eigen::Vector2d>& points, const std::vector<double>& flux,
                const std::vector<int>& group, const ReferenceTriple& triple, const GridOptions& o,
                const InsideImageFn& inside_image) {
  GridFit fit;

  // The group's blobs at least min_flux bright are dots of this landmark.
  const double median_reference_flux =
      MedianOfThree(flux[triple.a], flux[triple.b], flux[triple.c]);
  const double min_flux = o.min_relative_flux * median_reference_flux;
  const Eigen::Vector2d A = points[triple.a], B = points[triple.b], C = points[triple.c];
  const Eigen::Vector2d ex = (B - A) / 3.0, ey = (C - B) / 3.0;
  fit.pitch_px = 0.5 * (ex.norm() + ey.norm());
  Eigen::Matrix3d H;
  H << ex.x(), ey.x(), A.x(), ex.y(), ey.y(), A.y(), 0, 0, 1;
  if (std::abs(H.determinant()) < 1e-9) return fit;
  // Affine guess from the references, then up to two least-squares affine refinements
  // through every dot found, each followed by a fresh assignment.
  std::array<int, kCellCount> previous{};
  for (int round = 0; round < 3; ++round) {
    fit.verdict = Assign(points, flux, group, min_flux, H, o, fit);
    if (fit.verdict != GridVerdict::kOk) return fit;
    // The same dots as the round before give the same refinement: done.
    if (round == 2 || (round == 1 && fit.dot_of_cell == previous)) break;
    previous = fit.dot_of_cell;
    // Affine is enough to assign dots to cells (tilt is small); the detector fits the
    // homography once for the landmark it accepts.
    std::array<Eigen::Vector2d, kCellCount> grid, image;
    std::size_t count = 0;
    for (int k = 0; k < kCellCount; ++k) {
      if (fit.dot_of_cell[k] < 0) continue;
      grid[count] = Eigen::Vector2d(k % 4, k / 4);
      image[count++] = points[fit.dot_of_cell[k]];
    }
    const auto refined = FitAffine(grid.data(), image.data(), count);
    if (!refined) break;
    H = *refined;
  }
  fit.H_image_grid = H;
  if (fit.pattern & kOrientationMask) {
    fit.verdict = GridVerdict::kBadPattern;
    return fit;
  }
  std::array<Eigen::Vector2d, kCellCount> cell_centres;
  for (int k = 0; k < kCellCount; ++k) {
    const Cell c = CellOfBit(k);
    cell_centres[k] = ApplyHomography(H, Eigen::Vector2d(c.x, c.y));
  }
  if (!inside_image(cell_centres.data(), kCellCount, o.border_margin * fit.pitch_px)) {
    fit.verdict = GridVerdict::kOutsideImage;
    return fit;
  }
  fit.verdict = GridVerdict::kOk;
  return fit;
}

}  // namespace zenith::detect
