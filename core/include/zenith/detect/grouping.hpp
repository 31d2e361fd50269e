// Detection stage 4: group dot blobs into landmark candidates by single linkage. Two
// blobs link when closer than link_factor times the smaller dot diameter: dots of one
// landmark are at most 3 pitches (7.5 dot diameters for the default type) from a
// neighbour, while landmarks are mounted far apart.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace zenith::detect {

struct GroupingOptions {
  double link_factor = 9.0;
  // Dot diameters below this are taken as this (blurred tiny dots measure small).
  double min_dot_diameter_px = 1.6;
  int min_group_size = 4;    // 3 reference dots and at least one data dot
  int max_group_size = 256;  // larger groups are clutter (e.g. a grid of ceiling lights)

  bool IsValid(std::string* why) const;
};

// points and diameters of the candidate blobs; returns groups of indices into them.
std::vector<std::vector<int>> GroupBlobs(const std::vector<Eigen::Vector2d>& points,
                                         const std::vector<double>& diameters_px,
                                         const GroupingOptions& options);

}  // namespace zenith::detect
