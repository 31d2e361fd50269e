// Stage 9: light between the cells.
#include "light_between_cells.hpp"

#include <algorithm>

#include "photometry.hpp"
#include "zenith/geometry/homography.hpp"

namespace zenith::detect {

const char* CheckLightBetweenCells(const cv::Mat& image, const FittingGeometry& geometry,
                                   const Candidate& a, const CellCheckOptions& options,
                                   const Eigen::Vector2d* tolerated_blob_grid) {
  const DiscWindow window(std::max(1.0, std::min(a.cell_radius, 0.3 * a.window_pitch_px)));
  std::array<Eigen::Vector2d, 9> between;
  int count = 0;
  for (int i = 0; i < 9; ++i) {
    const Eigen::Vector2d at(i % 3 + 0.5, i / 3 + 0.5);
    if (tolerated_blob_grid && (at - *tolerated_blob_grid).norm() < kToleratedBlobReach) continue;
    between[count++] = geometry.ToCaptured(ApplyHomography(a.fit.H_image_grid, at));
  }
  std::array<double, 9> flux{};
  const double limit = options.between_fraction * a.reference_flux;
  bool lit = false;
  // A point darker than the limit needs no ring.
  DiscFluxes(image, between.data(), count, window, limit, flux.data(), [&](int, double f) {
    lit = f > limit;
    return lit;
  });
  return lit ? "light between the cells" : nullptr;
}

}  // namespace zenith::detect
