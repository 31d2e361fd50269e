// Stage 10: centroid refinement.
#include "centroid_refinement.hpp"

#include <algorithm>
#include <cmath>

#include "photometry.hpp"
#include "zenith/geometry/homography.hpp"
#include "zenith/landmark/codec.hpp"

namespace zenith::detect {

bool CentroidOptions::IsValid(std::string* why) const {
  auto fail = [why](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (!(window_pitch_fraction > 0.0 && window_pitch_fraction <= 0.5)) {
    return fail("centroid.window_pitch_fraction must be in (0, 0.5]");
  }
  if (iterations < 1 || iterations > 20) return fail("centroid.iterations must be in 1..20");
  return true;
}

CentroidRefiner::CentroidRefiner(const cv::Mat& image, const FittingGeometry& geometry,
                                 const std::vector<double>& diameters_px,
                                 const CentroidOptions& options)
    : image_(image), geometry_(geometry), diameters_px_(diameters_px), options_(options) {
  grid_.reserve(kCellCount);
  fitted_.reserve(kCellCount);
}

Detection CentroidRefiner::Refine(Candidate& a) {
  Detection d = std::move(a.detection);
  d.pitch_px = a.fit.pitch_px;
  d.rms_cells = a.fit.rms_cells;
  grid_.clear();
  fitted_.clear();
  d.dots.reserve(kCellCount);
  const double radius_cap = std::max(1.5, options_.window_pitch_fraction * a.window_pitch_px);
  // The dots are alike (one size printed or fitted), and so are their windows: from the
  // median blob diameter, robust to a blob grown by a speck or shrunk by noise. Cells lit
  // without a blob take the cap.
  std::array<double, kCellCount> dot_diameters{};
  int blob_dots = 0;
  for (int g : a.fit.dot_of_cell) {
    if (g >= 0) dot_diameters[blob_dots++] = diameters_px_[g];
  }
  std::nth_element(dot_diameters.begin(), dot_diameters.begin() + blob_dots / 2,
                   dot_diameters.begin() + blob_dots);
  const double dot_radius =
      blob_dots ? std::max(1.5, std::min(radius_cap, 0.5 * dot_diameters[blob_dots / 2] + 1.5))
                : radius_cap;
  // The dots to re-measure, with their windows. Their first backgrounds are the cells'
  // where the rings are alike (the same radius about the same pixel), the others' all at
  // once.
  std::array<int, 16> refined{}, start_u{}, start_v{}, ring_of{};
  std::array<const Window*, 16> refine_windows{}, ring_windows{};
  std::array<std::optional<int>, 16> start_background;
  WindowCache refine_cache;
  int refine_count = 0, ring_count = 0;
  for (int k = 0; k < kCellCount; ++k) {
    const int g = a.fit.dot_of_cell[k];
    if (!(a.pattern & (1u << k)) || !(options_.refine || g < 0)) continue;
    const double radius = g < 0 ? radius_cap : dot_radius;
    const int i = refine_count++;
    refined[i] = k;
    refine_windows[i] = &refine_cache.Get(radius);
    if (radius == a.cell_radius) {
      start_background[i] = a.cell_background[k];
      continue;
    }
    const int j = ring_count++;
    ring_of[j] = i;
    ring_windows[j] = refine_windows[i];
    start_u[j] = RoundToInt(a.cell_px[k].x());
    start_v[j] = RoundToInt(a.cell_px[k].y());
  }
  std::array<std::optional<int>, 16> ring_background;
  RingBackgrounds(image_, start_u.data(), start_v.data(), ring_windows.data(), ring_count,
                  ring_background.data());
  for (int j = 0; j < ring_count; ++j) start_background[ring_of[j]] = ring_background[j];
  for (int k = 0, i = 0; k < kCellCount; ++k) {
    if (!(a.pattern & (1u << k))) continue;
    Eigen::Vector2d c = a.cell_px[k];
    if (i < refine_count && refined[i] == k) {
      c = Measure(image_, c, *refine_windows[i], options_.iterations, true, start_background[i])
              .center_px;
      ++i;
    }
    d.dots.push_back({k, c});
    const Cell cell = CellOfBit(k);
    grid_.emplace_back(cell.x, cell.y);
    fitted_.push_back(geometry_.ToFitting(c));
  }
  const Eigen::Matrix3d H = FitProjectiveOrAffine(grid_, fitted_).value_or(a.fit.H_image_grid);
  d.center_px = geometry_.ToCaptured(ApplyHomography(H, {1.5, 1.5}));
  const Eigen::Vector2d ahead = geometry_.ToCaptured(ApplyHomography(H, {1.5 + 1e-3, 1.5}));
  d.yaw_image_rad = std::atan2(ahead.y() - d.center_px.y(), ahead.x() - d.center_px.x());
  return d;
}

}  // namespace zenith::detect
