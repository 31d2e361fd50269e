// Detection stage 8: the ID of a landmark's pattern. Without a map, under the default
// type; with a map, under the handedness of each of its types, and the landmark must be
// in the map with that type: otherwise its plain decode is reported as unknown.
#pragma once

#include <cstdint>
#include <string>

#include "candidate.hpp"
#include "zenith/landmark/landmark_map.hpp"

namespace zenith::detect {

// Sets candidate.detection's id and type and candidate.known from candidate.pattern. A
// candidate with an uncertain cell is known only when exactly one of its two readings is
// in the map; its pattern is then that reading.
// Returns why no ID can be given, nullptr when one is.
const char* MatchId(const LandmarkMap* map, const std::string& default_type_name,
                    const LandmarkType& default_type, Candidate& candidate);

}  // namespace zenith::detect
