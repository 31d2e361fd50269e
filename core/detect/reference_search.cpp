// Stage 5: reference triples (seed paper eq. 25), tolerant of perspective and distortion.
#include "zenith/detect/reference_search.hpp"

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
  return true;
}

std::vector<ReferenceTriple> FindReferenceTriples(const std::vector<Eigen::Vector2d>& points,
                                                  const std::vector<double>& diameters_px,
                                                  const std::vector<int>& group,
                                                  const ReferenceSearchOptions& o) {
  std::vector<ReferenceTriple> triples;
  const double min_ratio = o.min_axis_ratio_known_id;
  struct Neighbour {
    int index;
    double distance;
  };
  std::vector<Neighbour> neighbours;
  neighbours.reserve(group.size());
  for (int b : group) {
    neighbours.clear();
    for (int other : group) {
      if (other == b) continue;
      const double d = (points[other] - points[b]).norm();
      // The legs' mean is within the bounds, and neither leg is more than 1 / ratio times
      // the other.
      if (d >= o.min_leg_px * 2 * min_ratio / (1 + min_ratio) &&
          d <= o.max_leg_px * 2 / (1 + min_ratio)) {
        neighbours.push_back({other, d});
      }
    }
    std::sort(neighbours.begin(), neighbours.end(),
              [](const Neighbour& x, const Neighbour& y) { return x.distance < y.distance; });
    for (std::size_t i = 0; i < neighbours.size(); ++i) {
      // Partners of similar distance follow i in the sorted list.
      for (std::size_t j = i + 1; j < neighbours.size(); ++j) {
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
        if (axis_ratio < min_ratio) continue;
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
        t.axis_ratio = axis_ratio;
        t.leg_px = mean;
        triples.push_back(t);
      }
    }
  }
  // Largest first: the references span the whole landmark, so they come before the
  // smaller right triangles that any grid of dots contains.
  std::sort(triples.begin(), triples.end(), [](const ReferenceTriple& x, const ReferenceTriple& y) {
    return x.leg_px != y.leg_px ? x.leg_px > y.leg_px : x.axis_ratio > y.axis_ratio;
  });
  return triples;
}

}  // namespace zenith::detect
