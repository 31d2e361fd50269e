// Stage 5: reference triples (seed paper eq. 25), tolerant of perspective and distortion.
#include "zenith/detect/reference_search.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "median_network.hpp"

namespace zenith::detect {

bool ReferenceSearchOptions::IsValid(std::string* why) const {
  auto fail = [why](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (!(min_axis_ratio > 0.0 && min_axis_ratio <= 1.0))
    return fail("min_axis_ratio must be in (0, 1]");
  if (!(min_axis_ratio_known_id > 0.0 && min_axis_ratio_known_id <= min_axis_ratio))
    return fail("min_axis_ratio_known_id must be in (0, min_axis_ratio]");
  if (!(min_leg_px > 0.0) || !(max_leg_px >= min_leg_px))
    return fail("need 0 < min_leg_px <= max_leg_px");
  if (!(max_dot_pitch_ratio > 0.0)) return fail("max_dot_pitch_ratio must be > 0");
  if (!(max_triples_per_dot >= 1)) return fail("max_triples_per_dot must be >= 1");
  if (!(max_neighbours >= 2)) return fail("max_neighbours must be >= 2");
  return true;
}

ReferenceTriples FindReferenceTriples(
    const std::vector<Eigen::Vector2d>& points, const std::vector<double>& diameters_px,
    const std::vector<double>& flux, const std::vector<int>& group, const ReferenceSearchOptions& o,
    const GroupingOptions& grouping, const OrientationCellTest& orientation_cell) {
  ReferenceTriples out;
  std::vector<ReferenceTriple>& triples = out.triples;
  triples.reserve(4 * group.size());  // a landmark's dots form a few
  const double min_ratio = o.min_axis_ratio_known_id;
  struct Neighbour {
    int index;
    double distance;
  };
  std::vector<Neighbour> neighbours;
  neighbours.reserve(group.size());
  // Whether a dot of the group lies in the orientation cell (0,3) of the grid through
  // A, B, C, at A + C - B: among b's neighbours at about that distance.
  const auto orientation_cell_lit = [&](int a, int b, int c, double largest_singular_value) {
    const Eigen::Vector2d A = points[a], B = points[b], C = points[c];
    Eigen::Matrix2d grid_to_image;  // columns: one pitch along +X, along +Y
    grid_to_image.col(0) = (B - A) / 3.0;
    grid_to_image.col(1) = (C - B) / 3.0;
    const Eigen::Matrix2d image_to_grid = grid_to_image.inverse();
    const Eigen::Vector2d D = A + C - B;
    // A tolerance in pitches is at most this many pixels along any direction.
    const double radius_px = orientation_cell.tolerance_pitches * largest_singular_value / 3.0;
    const double distance = (D - B).norm();
    const double min_flux =
        orientation_cell.min_relative_flux * MedianOfThree(flux[a], flux[b], flux[c]);
    auto it = std::lower_bound(neighbours.begin(), neighbours.end(), distance - radius_px,
                               [](const Neighbour& n, double d) { return n.distance < d; });
    for (; it != neighbours.end() && it->distance <= distance + radius_px; ++it) {
      if (!(flux[it->index] >= min_flux)) continue;
      const Eigen::Vector2d q = image_to_grid * (points[it->index] - A) - Eigen::Vector2d(0, 3);
      if (q.squaredNorm() <=
          orientation_cell.tolerance_pitches * orientation_cell.tolerance_pitches)
        return true;
    }
    return false;
  };
  for (int b : group) {
    // B's nearest dot of its own landmark is at least the pitch along the landmark's
    // shorter axis away (a third of the smaller singular value of the legs), and the
    // grouping linked them: that pitch is within B's link reach. Neither leg is then
    // longer than 3 reach / min_ratio.
    const double reach_px =
        grouping.link_factor * std::max(diameters_px[b], grouping.min_dot_diameter_px);
    const double max_distance =
        std::min(o.max_leg_px * 2 / (1 + min_ratio), 3 * reach_px / min_ratio);
    neighbours.clear();
    for (int other : group) {
      if (other == b) continue;
      const double d = (points[other] - points[b]).norm();
      // The legs' mean is within the bounds, and neither leg is more than 1 / ratio times
      // the other.
      if (d >= o.min_leg_px * 2 * min_ratio / (1 + min_ratio) && d <= max_distance) {
        neighbours.push_back({other, d});
      }
    }
    const auto nearer = [](const Neighbour& x, const Neighbour& y) {
      return x.distance < y.distance;
    };
    std::sort(neighbours.begin(), neighbours.end(), nearer);
    // Pairs among the nearest; the orientation cell is looked up among all.
    const std::size_t nearest =
        std::min(neighbours.size(), static_cast<std::size_t>(o.max_neighbours));
    for (std::size_t i = 0; i < nearest; ++i) {
      // Partners of similar distance follow i in the sorted list.
      for (std::size_t j = i + 1; j < nearest; ++j) {
        const double d1 = neighbours[i].distance, d2 = neighbours[j].distance;
        // The singular values bound the legs: d1 / d2 >= their ratio.
        if (d1 < min_ratio * d2) break;
        const double mean = 0.5 * (d1 + d2);
        if (mean < o.min_leg_px || mean > o.max_leg_px) continue;
        const Eigen::Vector2d e1 = points[neighbours[i].index] - points[b];
        const Eigen::Vector2d e2 = points[neighbours[j].index] - points[b];
        // Singular values of [e1 e2] from the trace and determinant of its Gram matrix.
        const double trace = d1 * d1 + d2 * d2, det = std::abs(e1.x() * e2.y() - e1.y() * e2.x());
        const double spread = std::sqrt(std::max(0.0, trace * trace - 4.0 * det * det));
        const double largest2 = 0.5 * (trace + spread), smallest2 = 0.5 * (trace - spread);
        const double axis_ratio = std::sqrt(std::max(0.0, smallest2) / largest2);
        if (axis_ratio < min_ratio || smallest2 > 9 * reach_px * reach_px) continue;
        const double median_diameter = MedianOfThree(
            diameters_px[neighbours[i].index], diameters_px[b], diameters_px[neighbours[j].index]);
        if (median_diameter > o.max_dot_pitch_ratio * mean / 3.0) continue;
        // +X = A->B and +Y = B->C turn clockwise on screen (positive cross product with v
        // down): B - A = -e_A and C - B = e_C, so cross(-e_A, e_C) > 0.
        const double cross = e1.x() * e2.y() - e1.y() * e2.x();
        ReferenceTriple t;
        t.b = b;
        if (-cross > 0) {  // e1 is A (cross(-e1, e2) = -cross(e1, e2))
          t.a = neighbours[i].index;
          t.c = neighbours[j].index;
        } else {
          t.a = neighbours[j].index;
          t.c = neighbours[i].index;
        }
        if (orientation_cell_lit(t.a, t.b, t.c, std::sqrt(largest2))) continue;
        t.axis_ratio = axis_ratio;
        t.leg_px = mean;
        triples.push_back(t);
      }
    }
  }
  const auto smaller = [](const ReferenceTriple& x, const ReferenceTriple& y) {
    return x.leg_px != y.leg_px ? x.leg_px < y.leg_px : x.axis_ratio > y.axis_ratio;
  };
  const std::size_t budget = static_cast<std::size_t>(o.max_triples_per_dot) * group.size();
  if (triples.size() > budget) {
    std::nth_element(triples.begin(), triples.begin() + budget, triples.end(), smaller);
    out.over_budget = static_cast<int>(triples.size() - budget);
    triples.resize(budget);
  }
  std::sort(triples.begin(), triples.end(), smaller);
  return out;
}

}  // namespace zenith::detect
