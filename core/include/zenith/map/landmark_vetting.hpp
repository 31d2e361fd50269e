// Vetting a built map: the landmarks that cannot all be real.
//
// Without a map to check against, a missed or spurious dot reads as another valid ID, and
// a partly seen landmark as a landmark at the wrong height. Such misreads are rare and
// seen in few frames, next to the real landmark they come from. Three rules find them:
//   ambiguity: two landmarks whose grids would overlap on the ceiling (centres closer
//     than 3 pitches and a dot), or one bit apart within 4 pitches, cannot both be
//     there: the one seen in more frames stays, the other is excluded (both when they
//     were seen equally often, unless one is established);
//   evidence: a landmark seen in fewer than min_observations frames is excluded;
//   height: a landmark more than max_height_deviation off the median height of its
//     neighbours (the height_neighbours nearest) is excluded unless asked.
// Established landmarks (the reference, those of a map being extended) are reported but
// never excluded.
#pragma once

#include <set>
#include <string>
#include <vector>

#include "zenith/landmark/landmark_map.hpp"

namespace zenith::map {

struct VettingOptions {
  int min_observations = 3;            // frames
  double max_height_deviation = 0.25;  // fraction of the neighbours' median height
  int height_neighbours = 6;
  bool keep_height_outliers = false;

  bool IsValid(std::string* why) const;
};

enum class VettingRule { kAmbiguous, kFewObservations, kHeightOutlier };
const char* ToString(VettingRule rule);  // "ambiguous", "few_observations", "height_outlier"

struct VettingFinding {
  int id = 0;
  VettingRule rule = VettingRule::kAmbiguous;
  int other_id = 0;  // kAmbiguous: the landmark it competes with
  bool excluded = false;
  std::string reason;  // one line, for people
};

// `map`: landmarks with their observation counts (frames; a landmark without one counts
// as established). Findings in the order of the map's landmarks, each rule at most once
// per landmark.
std::vector<VettingFinding> VetLandmarks(const LandmarkMap& map, const std::set<int>& established,
                                         const VettingOptions& options);
// The IDs of the excluded findings (a landmark may break more than one rule).
std::set<int> ExcludedIds(const std::vector<VettingFinding>& findings);

}  // namespace zenith::map
