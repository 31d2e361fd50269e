// Stage 9c: nothing on the landmark but its dots.
#include "blobs_on_landmark.hpp"

#include <algorithm>
#include <cmath>

#include "zenith/detect/grid_decode.hpp"
#include "zenith/geometry/homography.hpp"

namespace zenith::detect {
BlobsOnLandmark CountBlobsOnLandmark(const std::vector<Blob>& blobs,
                                     const std::array<int, 16>& own_blob,
                                     const FittingGeometry& geometry, const Candidate& c,
                                     const GridOptions& o, const BlobFilterOptions& filter,
                                     double min_weight) {
  // The captured-pixel box that holds the grid and its margin: cell_px spans the cells,
  // and the margin is added at the largest pitch (a lens varies it across the grid).
  double u_min = c.cell_px[0].x(), u_max = u_min, v_min = c.cell_px[0].y(), v_max = v_min;
  for (const Eigen::Vector2d& p : c.cell_px) {
    u_min = std::min(u_min, p.x());
    u_max = std::max(u_max, p.x());
    v_min = std::min(v_min, p.y());
    v_max = std::max(v_max, p.y());
  }
  const double reach = (o.off_grid_margin + 0.5) * std::max(u_max - u_min, v_max - v_min) / 3.0;
  const Eigen::Matrix3d H_grid_image = c.fit.H_image_grid.inverse();
  const double m = o.off_grid_margin;
  BlobsOnLandmark count;
  for (int i = 0; i < static_cast<int>(blobs.size()); ++i) {
    const Blob& b = blobs[i];
    const Eigen::Vector2d& p = b.centroid_px;
    if (p.x() < u_min - reach || p.x() > u_max + reach || p.y() < v_min - reach ||
        p.y() > v_max + reach)
      continue;
    if (b.weight < min_weight) continue;
    if (std::find(own_blob.begin(), own_blob.end(), i) != own_blob.end()) continue;
    if (b.u_min <= u_min && b.u_max >= u_max && b.v_min <= v_min && b.v_max >= v_max) continue;
    const Eigen::Vector2d q = ApplyHomography(H_grid_image, geometry.ToFitting(p));
    if (!(q.x() >= -m && q.x() <= 3 + m && q.y() >= -m && q.y() <= 3 + m)) continue;
    if (CellHolding(q, o.cell_tolerance) >= 0) continue;  // in a cell: the cell check's
    if (Classify(b, filter) != BlobVerdict::kKept)
      ++count.other;
    else
      ++(BesideTheBoard(q) ? count.dot_like_beside : count.dot_like);
  }
  return count;
}

}  // namespace zenith::detect
