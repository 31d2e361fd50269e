// Detection stage 5: the reference triple, dots (0,0), (3,0), (3,3): an isosceles right
// triangle with the right angle at (3,0) (the seed paper's eq. 25: legs of similar
// length, a dot product near zero). Tolerances allow for perspective, tilt and lens
// distortion. Labelled so that (0,0)->(3,0) is +X and (3,0)->(3,3) is +Y, which turns
// clockwise in the image (u right, v down), as every landmark does.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace zenith::detect {

struct ReferenceSearchOptions {
  double max_leg_ratio_error = 0.2;  // | |BA| - |BC| | / mean leg
  double max_cos_angle = 0.2;        // |cos| of the angle at B (about +-11.5 degrees)
  double min_leg_px = 6.0;           // 3 pitches of 2 px
  double max_leg_px = 1e9;
  // The references' blobs (their median equivalent diameter) at most this many pitches
  // (mean leg / 3) wide: wider dots would overlap their neighbours. Landmark dots are
  // narrower than the pitch (a type's dot_diameter_m < pitch_m), blur and all; the small
  // right triangles between a landmark's own dots, which imply a third of its pitch or
  // less, are not.
  double max_dot_pitch_ratio = 1.0;

  bool IsValid(std::string* why) const;
};

struct ReferenceTriple {
  int a = -1, b = -1, c = -1;  // (0,0), (3,0), (3,3), as indices into the points
  double score = 0.0;          // smaller is better: leg error + |cos|
  double leg_px = 0.0;         // mean leg length
};

// Every triple among `group` (indices into points and diameters_px, the blobs'
// equivalent diameters) that passes the tests, largest first (the references span the
// whole landmark; smaller right triangles lie inside it).
std::vector<ReferenceTriple> FindReferenceTriples(const std::vector<Eigen::Vector2d>& points,
                                                  const std::vector<double>& diameters_px,
                                                  const std::vector<int>& group,
                                                  const ReferenceSearchOptions& options);

}  // namespace zenith::detect
