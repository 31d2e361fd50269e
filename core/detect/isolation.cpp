// Stage 9b: the landmark stands alone.
#include "isolation.hpp"

#include <array>

#include "photometry.hpp"
#include "zenith/geometry/homography.hpp"

namespace zenith::detect {

const char* CheckIsolation(const cv::Mat& image, const FittingGeometry& geometry,
                           const Candidate& a, const CellCheckOptions& options) {
  // The 20 places of a 6 x 6 lattice around the 4 x 4 grid.
  std::array<Eigen::Vector2d, 20> around;
  int n = 0;
  for (int i = -1; i <= 4; ++i) {
    around[n++] = Eigen::Vector2d(i, -1);
    around[n++] = Eigen::Vector2d(i, 4);
  }
  for (int j = 0; j <= 3; ++j) {
    around[n++] = Eigen::Vector2d(-1, j);
    around[n++] = Eigen::Vector2d(4, j);
  }
  for (Eigen::Vector2d& p : around) p = geometry.ToCaptured(ApplyHomography(a.fit.H_image_grid, p));
  const DiscWindow window(a.cell_radius);
  const double low = options.present_fraction * a.reference_flux,
               high = options.max_fraction * a.reference_flux;
  int dot_like = 0;
  const auto count = [&](int, double f) {
    dot_like += f >= low && f <= high;
    return dot_like > options.max_dots_around;
  };
  std::array<double, 16> flux{};
  // DiscFluxes measures up to 16 places at a time; those darker than `low` need no ring.
  if (DiscFluxes(image, around.data(), 10, window, low, flux.data(), count) == 10)
    DiscFluxes(image, around.data() + 10, 10, window, low, flux.data(), count);
  return dot_like > options.max_dots_around ? "one of a lattice: dots around the grid" : nullptr;
}

}  // namespace zenith::detect
