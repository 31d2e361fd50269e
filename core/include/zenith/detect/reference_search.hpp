// Detection stage 5: the reference triple, dots (0,0), (3,0), (3,3): an isosceles right
// triangle with the right angle at (3,0) (the seed paper's eq. 25: legs of similar
// length, a dot product near zero). Labelled so that (0,0)->(3,0) is +X and (3,0)->(3,3)
// is +Y, which turns clockwise in the image (u right, v down), as every landmark does.
//
// A lens compresses the image unevenly: radially more than tangentially off the axis
// (barrel distortion), so that locally the landmark is seen through an affine map with
// unequal axes, which changes both the legs' ratio and the angle between them. The test
// bounds that map directly: the legs, as the columns of the 2 x 2 matrix that takes the
// landmark's axes to the image, must have singular values within min_axis_ratio of
// each other (1 for a similarity; 0.74 in the corners of a plumb_bob k1 = -0.28 lens at
// f = 410 px seen without its calibration). Where the map confirms the ID, a landmark
// may be compressed further, down to min_axis_ratio_known_id: the corners of a wide lens
// seen without its calibration (0.69 in those of plumb_bob k1 = -0.35; a lens's second-order change
// of scale across the landmark turns the compression's axis away from the radial one, so the
// direction does not tell a lens from a texture; the ID does). The search returns every triple down
// to the looser bound, each with its ratio.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "zenith/detect/grouping.hpp"

namespace zenith::detect {

struct ReferenceSearchOptions {
  // Smallest over largest singular value of [B - A, C - B]: the compression the local
  // view may have along one direction relative to the other.
  double min_axis_ratio = 0.8;
  double min_axis_ratio_known_id = 0.65;
  double min_leg_px = 6.0;  // 3 pitches of 2 px
  double max_leg_px = 1e9;
  // The references' blobs (their median equivalent diameter) at most this many pitches
  // (mean leg / 3) wide: wider dots would overlap their neighbours. Landmark dots are
  // narrower than the pitch (a type's dot_diameter_m < pitch_m), blur and all; the small
  // right triangles between a landmark's own dots, which imply a third of its pitch or
  // less, are not.
  double max_dot_pitch_ratio = 1.0;
  // A group yields at most this many triples per dot, smallest first. A landmark's
  // references are its largest right triangle, but a group that holds several landmarks
  // (LED boards mounted close) has far more triples across landmarks than within one,
  // and those are larger: smallest first, every landmark's references come within the
  // first 17 triples per dot of their group in the scenario matrix. A lattice of dots (a
  // perforated, back-lit panel) would otherwise give hundreds of thousands.
  int max_triples_per_dot = 64;
  // B's references are among its this many nearest dots of the group. A landmark has 13
  // dots besides B, and its references are 3 pitches from B; only specks and dots of
  // other landmarks come nearer: at most 17 dots in the scenario matrix. A lattice of
  // dots would otherwise make the search quadratic in the group for every B.
  int max_neighbours = 48;

  bool IsValid(std::string* why) const;
};

// A landmark's orientation cell (0,3) is always empty. Under the affine map the triple
// implies, a group dot within tolerance_pitches of that cell and at least
// min_relative_flux times as bright as the references' median makes the triple no
// landmark's references (the grid fit would find the orientation cell lit). The
// detector takes both from GridOptions (cell_tolerance, min_relative_flux).
struct OrientationCellTest {
  double tolerance_pitches = 0.3;
  double min_relative_flux = 0.4;
};

struct ReferenceTriple {
  int a = -1, b = -1, c = -1;  // (0,0), (3,0), (3,3), as indices into the points
  double axis_ratio = 1.0;     // smallest over largest singular value
  double leg_px = 0.0;         // mean leg length
};

struct ReferenceTriples {
  std::vector<ReferenceTriple> triples;  // smallest legs first
  int over_budget = 0;                   // triples that passed the tests beyond max_triples_per_dot
};

// Every triple among `group` (indices into points, diameters_px, the blobs' equivalent
// diameters, and flux, their summed brightness) that passes the tests, smallest legs
// first, at most max_triples_per_dot per dot of the group.
ReferenceTriples FindReferenceTriples(const std::vector<Eigen::Vector2d>& points,
                                      const std::vector<double>& diameters_px,
                                      const std::vector<double>& flux,
                                      const std::vector<int>& group,
                                      const ReferenceSearchOptions& options,
                                      const GroupingOptions& grouping,
                                      const OrientationCellTest& orientation_cell);

}  // namespace zenith::detect
