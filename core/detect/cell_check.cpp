// Stage 7: the cell check.
#include "cell_check.hpp"

#include <algorithm>

#include "photometry.hpp"
#include "zenith/geometry/homography.hpp"
#include "zenith/landmark/codec.hpp"

namespace zenith::detect {

bool CellCheckOptions::IsValid(std::string* why) const {
  if (!(absent_fraction >= 0.0 && absent_fraction < present_fraction && present_fraction <= 1.0 &&
        max_fraction >= 1.0 && max_fraction_with_speck >= max_fraction &&
        min_speck_cell_pitch_px >= 0.0 && between_fraction > 0.0 && window_pitch_fraction > 0.0 &&
        window_pitch_fraction <= 0.5 && max_dots_around >= 0)) {
    if (why)
      *why =
          "need 0 <= absent_fraction < present_fraction <= 1 <= max_fraction <= "
          "max_fraction_with_speck, min_speck_cell_pitch_px >= 0, window in (0, "
          "0.5], max_dots_around >= 0";
    return false;
  }
  return true;
}

double FittingGeometry::ShorterAxisPitch(const Eigen::Matrix3d& H) const {
  const Eigen::Vector2d centre = ToCaptured(ApplyHomography(H, {1.5, 1.5}));
  const double x = (ToCaptured(ApplyHomography(H, {2.0, 1.5})) - centre).norm();
  const double y = (ToCaptured(ApplyHomography(H, {1.5, 2.0})) - centre).norm();
  return 2.0 * std::min(x, y);
}

const char* CheckCells(const cv::Mat& image, const FittingGeometry& geometry,
                       const std::vector<Eigen::Vector2d>& captured_px,
                       double reference_diameter_px, const CellCheckOptions& options,
                       Candidate& a) {
  a.window_pitch_px = geometry.ShorterAxisPitch(a.fit.H_image_grid);
  // The window holds a dot with its blur (the references' blobs, 1.5 px more in radius)
  // and no more: where dots are far smaller than the pitch (LEDs), a pitch-sized window
  // would add the noise and the background error of many pixels.
  const DiscWindow window(
      std::clamp(0.5 * reference_diameter_px + 1.5, 1.5,
                 std::max(1.5, options.window_pitch_fraction * a.window_pitch_px)));
  // Windows wider than half the short-axis pitch take light from the neighbouring cells.
  if (window.radius > 0.5 * a.window_pitch_px) return "too small to check its cells";
  std::array<double, 16> cell_flux{};
  std::array<int, 16> cell_u{}, cell_v{};  // the pixels nearest to the cell centres
  for (int k = 0; k < kCellCount; ++k) {
    const Cell c = CellOfBit(k);
    a.cell_px[k] =
        a.fit.dot_of_cell[k] >= 0
            ? captured_px[a.fit.dot_of_cell[k]]
            : geometry.ToCaptured(ApplyHomography(a.fit.H_image_grid, Eigen::Vector2d(c.x, c.y)));
    cell_u[k] = RoundToInt(a.cell_px[k].x());
    cell_v[k] = RoundToInt(a.cell_px[k].y());
  }
  a.cell_radius = window.radius;
  {
    std::array<const Window*, 16> windows;
    windows.fill(&window);
    RingBackgrounds(image, cell_u.data(), cell_v.data(), windows.data(), kCellCount,
                    a.cell_background.data());
  }
  const auto measure_cell = [&](int k) {
    cell_flux[k] = a.cell_background[k]
                       ? DiscFlux(image, cell_u[k], cell_v[k], window, *a.cell_background[k])
                       : 0.0;
  };
  // The references first; the other cells in bit order until the first problem.
  for (int k : {0, 3, 15}) measure_cell(k);
  double ref[3] = {cell_flux[0], cell_flux[3], cell_flux[15]};
  std::sort(ref, ref + 3);
  a.reference_flux = ref[1];
  if (!(ref[1] > 0.0)) return "no reference flux";
  // The cell that holds the grid's foreign blob (a speck beside a cell, farther from it
  // than the cell tolerance): its light may be the speck's alone. Only at pitches where
  // a speck that far off the cell is not a dot of a grid fitted slightly wrong.
  const int speck_cell =
      a.fit.foreign_blob >= 0 && a.window_pitch_px >= options.min_speck_cell_pitch_px
          ? CellHolding(a.fit.foreign_blob_grid, 0.5)
          : -1;
  a.pattern = 0;
  a.uncertain = 0;
  a.uncertain_from_speck = false;
  a.speck_cell_lit = false;
  a.overbright = 0;
  // At most one data cell or the orientation cell is left uncertain, for the map to read
  // (stage 8); the orientation cell lit is no landmark, so the map can read it only empty.
  const auto leave_uncertain = [&a](std::uint16_t bit) {
    if (a.uncertain || (bit & kReferenceMask)) return false;
    a.uncertain = bit;
    return true;
  };
  for (int k = 0; k < kCellCount; ++k) {
    if (k != 0 && k != 3 && k != 15) measure_cell(k);
    const double relative = cell_flux[k] / ref[1];
    const std::uint16_t bit = static_cast<std::uint16_t>(1u << k);
    if (relative > options.max_fraction) {
      // One cell as bright as a dot and a speck together, on a landmark the map confirms:
      // a reference is lit all the same; a data cell may be the speck alone.
      if (a.overbright || relative > options.max_fraction_with_speck)
        return "dots of unequal brightness";
      a.overbright = bit;
      if (bit & kCornerMask)
        a.pattern |= bit;
      else if (!leave_uncertain(bit))
        return "uncertain cell";
    } else if (k == speck_cell && a.fit.dot_of_cell[k] < 0 && relative > options.absent_fraction) {
      // No dot was seen in the cell, only the speck beside its centre: lit or empty.
      if (!leave_uncertain(bit)) return "uncertain cell";
      a.uncertain_from_speck = true;
      a.speck_cell_lit = relative >= options.present_fraction;
    } else if (relative >= options.present_fraction) {
      a.pattern |= bit;
    } else if (relative > options.absent_fraction && !leave_uncertain(bit)) {
      return "uncertain cell";
    }
  }
  if ((a.pattern & kReferenceMask) != kReferenceMask) return "reference dot too faint";
  if (a.pattern & kOrientationMask) return "orientation cell lit";
  // The threshold must have seen a data dot too, as grouping assumes (three references
  // and one data dot): three blobs fit any affine grid exactly, and cells lit by flux
  // alone at such a grid are too weak a proof of a landmark.
  if ((a.fit.pattern & ~kReferenceMask) == 0) return "no data dot seen as a blob";
  return nullptr;
}

}  // namespace zenith::detect
