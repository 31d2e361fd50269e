// Detection stage 9c: nothing lies on a landmark but its dots. The grid fit sees only the
// dots of the candidate's group, bright enough to be its dots; a faint speck between the
// cells, a blob too small to link to the group, or a lamp beside the grid is evidence
// too. Four specks at a large pitch make a landmark of one data dot, and at that pitch
// the cell windows and the points between the cells cover a small part of its area.
#pragma once

#include <vector>

#include "candidate.hpp"
#include "zenith/detect/blob_filter.hpp"
#include "zenith/detect/blobs.hpp"

namespace zenith::detect {

// The frame's blobs, other than the candidate's own dots (own_blob[k]: the blob of cell
// k, -1 for none), that lie on it: their centroid within o.off_grid_margin pitches
// outside its outer cells, or inside and farther than o.cell_tolerance from every cell
// centre (a blob in a cell is the cell check's to judge). A blob whose bounding box holds
// every cell (a sunlight patch the landmark is on) is its background, not on it.
struct BlobsOnLandmark {
  int dot_like = 0;         // passing the blob filter: specks
  int dot_like_beside = 0;  // of them, past the board's edge (half a pitch outside)
  int other = 0;            // lamps, sunlight edges
};
BlobsOnLandmark CountBlobsOnLandmark(const std::vector<Blob>& blobs,
                                     const std::array<int, 16>& own_blob,
                                     const FittingGeometry& geometry, const Candidate& candidate,
                                     const GridOptions& o, const BlobFilterOptions& filter,
                                     double min_weight);

}  // namespace zenith::detect
