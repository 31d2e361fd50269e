// Stage 12: a landmark of the map at the cells a pose predicts.
#include "predicted_cells.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "photometry.hpp"
#include "zenith/geometry/homography.hpp"
#include "zenith/landmark/codec.hpp"

namespace zenith::detect {

bool PredictedCellOptions::IsValid(std::string* why) const {
  auto fail = [why](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (!(min_pitch_px >= 2.0)) return fail("predicted.min_pitch_px must be >= 2");
  if (!(max_offset_pitches > 0.0 && max_offset_pitches <= 0.5))
    return fail("predicted.max_offset_pitches must be in (0, 0.5]");
  if (!(min_dot_sigma > 0.0 && max_empty_sigma > 0.0 && min_landmark_sigma >= min_dot_sigma))
    return fail(
        "predicted: need min_dot_sigma > 0, max_empty_sigma > 0, min_landmark_sigma >= "
        "min_dot_sigma");
  if (iterations < 1 || iterations > 20) return fail("predicted.iterations must be in 1..20");
  return true;
}

namespace {

// The mean distance between neighbouring cells along the grid's x (a row's cells) and
// along its y (a column's).
std::pair<double, double> AxisPitches(const std::array<Eigen::Vector2d, kCellCount>& cell_px) {
  double along_x = 0.0, along_y = 0.0;
  for (int i = 0; i < kGridSize; ++i) {
    for (int j = 0; j + 1 < kGridSize; ++j) {
      along_x += (cell_px[BitIndex({j + 1, i})] - cell_px[BitIndex({j, i})]).norm();
      along_y += (cell_px[BitIndex({i, j + 1})] - cell_px[BitIndex({i, j})]).norm();
    }
  }
  constexpr double kPairs = kGridSize * (kGridSize - 1);
  return {along_x / kPairs, along_y / kPairs};
}

// The disc's pixel count, and the sum over its pixels of du^2 (as of dv^2).
std::pair<int, double> DiscMoments(const DiscWindow& window) {
  const int reach = FloorToInt(window.radius);
  int count = 0;
  double du2 = 0.0;
  for (int dv = -reach; dv <= reach; ++dv) {
    const double w = window.HalfWidth(dv);
    count += 2 * static_cast<int>(w) + 1;
    du2 += w * (w + 1) * (2 * w + 1) / 3.0;
  }
  return {count, du2};
}

}  // namespace

const char* CheckPredictedCells(const cv::Mat& image, const FittingGeometry& geometry,
                                const std::array<Eigen::Vector2d, kCellCount>& cell_px,
                                std::uint16_t pattern, double dot_diameter_pitches, double noise_dn,
                                const PredictedCellOptions& options, const CellCheckOptions& cells,
                                const GridOptions& grid, int min_dots_for_speck,
                                Detection& detection) {
  const auto [pitch_x, pitch_y] = AxisPitches(cell_px);
  const double pitch = std::min(pitch_x, pitch_y);
  if (!(pitch >= options.min_pitch_px)) return "predicted: too small to check its cells";
  // A window for the dot with its blur, as the cell check's (the dot's size from its type).
  const DiscWindow window(std::clamp(0.5 * dot_diameter_pitches * pitch + 1.5, 1.5,
                                     std::max(1.5, cells.window_pitch_fraction * pitch)));
  if (window.radius > 0.5 * pitch) return "predicted: too small to check its cells";
  std::array<int, kCellCount> u{}, v{};
  for (int k = 0; k < kCellCount; ++k) {
    u[k] = RoundToInt(cell_px[k].x());
    v[k] = RoundToInt(cell_px[k].y());
    if (u[k] < window.reach || v[k] < window.reach || u[k] + window.reach >= image.cols ||
        v[k] + window.reach >= image.rows)
      return "predicted: partly outside the image";
  }
  std::array<const Window*, kCellCount> windows;
  windows.fill(&window);
  std::array<std::optional<int>, kCellCount> background;
  RingBackgrounds(image, u.data(), v.data(), windows.data(), kCellCount, background.data());

  // The dots, each re-centred from its predicted cell; they must stay near it and lie on
  // one grid (the affine test of the grid fit, stage 6).
  std::array<Eigen::Vector2d, kCellCount> at = cell_px;
  std::vector<Eigen::Vector2d> grid_xy, fitted_px;
  for (int k = 0; k < kCellCount; ++k) {
    if (!(pattern & (1u << k))) continue;
    at[k] = Measure(image, cell_px[k], window, options.iterations, true, background[k]).center_px;
    if (!((at[k] - cell_px[k]).norm() <= options.max_offset_pitches * pitch))
      return "predicted: a dot off its cell";
    const Cell c = CellOfBit(k);
    grid_xy.emplace_back(c.x, c.y);
    fitted_px.push_back(geometry.ToFitting(at[k]));
  }
  const auto affine = FitAffine(grid_xy, fitted_px);
  if (!affine) return "predicted: degenerate grid";
  const double fitted_pitch =
      0.5 * (affine->col(0).head<2>().norm() + affine->col(1).head<2>().norm());
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < grid_xy.size(); ++i)
    sum_sq += (ApplyHomography(*affine, grid_xy[i]) - fitted_px[i]).squaredNorm();
  sum_sq /= fitted_pitch * fitted_pitch;
  const int count = static_cast<int>(grid_xy.size());
  if (count > 3 && sum_sq > grid.max_fit_sigma * grid.max_fit_sigma * (2 * count - 6))
    return "predicted: dots scattered about their cells";
  const Eigen::Matrix3d H = FitProjectiveOrAffine(grid_xy, fitted_px).value_or(*affine);

  // Every cell's flux: at its re-centred dot, or where the grid puts an empty cell.
  for (int k = 0; k < kCellCount; ++k) {
    if (pattern & (1u << k)) continue;
    const Cell c = CellOfBit(k);
    at[k] = geometry.ToCaptured(ApplyHomography(H, Eigen::Vector2d(c.x, c.y)));
  }
  std::array<double, kCellCount> flux{};
  DiscFluxes(image, at.data(), kCellCount, window, -HUGE_VAL, flux.data(),
             [](int, double) { return false; });
  // A disc's flux varies with the noise of its pixels and of the ring's median (whose
  // variance is pi / 2 times a sample's over the samples), the latter over every pixel.
  const auto [n, du2] = DiscMoments(window);
  const double sigma = noise_dn * std::sqrt(n + n * n * M_PI / (2.0 * kRingSamples));
  std::array<double, kCellCount> dot_flux{};
  int dots = 0;
  for (int k = 0; k < kCellCount; ++k)
    if (pattern & (1u << k)) dot_flux[dots++] = flux[k];
  std::sort(dot_flux.begin(), dot_flux.begin() + dots);
  const double median = dot_flux[dots / 2], faintest = dot_flux[0], brightest = dot_flux[dots - 1];
  double sum = 0.0;
  for (int i = 0; i < dots; ++i) sum += dot_flux[i];
  if (!(faintest >= options.min_dot_sigma * sigma) ||
      !(sum >= options.min_landmark_sigma * sigma * std::sqrt(dots)))
    return "predicted: dot too faint";
  if (faintest < cells.present_fraction * median || brightest > cells.max_fraction * median)
    return "predicted: dots of unequal brightness";
  // Empty cells dark; one lit (a speck on it) only on a landmark of enough dots, as the
  // map tolerates a speck in Detect.
  const double empty_limit =
      std::max(options.max_empty_sigma * sigma, cells.absent_fraction * median);
  int lit_empty = 0;
  for (int k = 0; k < kCellCount; ++k) lit_empty += !(pattern & (1u << k)) && flux[k] > empty_limit;
  if (lit_empty > (dots >= min_dots_for_speck ? 1 : 0))
    return "predicted: a cell lit that the map has empty";
  // How well the dots are measured: about their mean offset from the prediction (which
  // an error of the pose, the map or the calibration shifts alike across one landmark),
  // their spread per axis, and at least what the noise moves a centroid (the noise over
  // the flux times the root of the window's second moment). A slope under the dots (a
  // glow's flank) or a speck in their windows spreads them: the localizer weighs them so.
  Eigen::Vector2d mean_offset = Eigen::Vector2d::Zero();
  double centroid_var = 0.0;
  for (int k = 0; k < kCellCount; ++k) {
    if (!(pattern & (1u << k))) continue;
    mean_offset += (at[k] - cell_px[k]) / dots;
    centroid_var += noise_dn * noise_dn * du2 / (flux[k] * flux[k]) / dots;
  }
  double spread2 = 0.0;
  for (int k = 0; k < kCellCount; ++k)
    if (pattern & (1u << k)) spread2 += (at[k] - cell_px[k] - mean_offset).squaredNorm();
  detection.dot_sigma_px = std::sqrt(std::max(spread2 / (2 * dots - 2), centroid_var));

  detection.dots.clear();
  for (int k = 0; k < kCellCount; ++k)
    if (pattern & (1u << k)) detection.dots.push_back({k, at[k]});
  detection.center_px = geometry.ToCaptured(ApplyHomography(H, {1.5, 1.5}));
  const Eigen::Vector2d ahead = geometry.ToCaptured(ApplyHomography(H, {1.5 + 1e-3, 1.5}));
  detection.yaw_image_rad =
      std::atan2(ahead.y() - detection.center_px.y(), ahead.x() - detection.center_px.x());
  detection.pitch_px = fitted_pitch;
  detection.rms_cells = std::sqrt(sum_sq / count);
  return nullptr;
}

}  // namespace zenith::detect
