// Whether a map offered on the fleet's map topic may replace the map a localizer uses.
// A map server with a bug, an operator's typo or a stale file must not take a fleet down:
//   - a map has an identity (map_id) and a version that only grows; a localizer follows
//     one map_id, and takes a higher version of it, or the same version again after the
//     map server restarted (the same content: nothing to do);
//   - a map that removes most landmarks, moves or changes the reference landmark, or
//     changes a landmark type in use (pitch, dot size, handedness) is held back unless it
//     carries the explicit `replace` flag, as is a map of another map_id.
#pragma once

#include <cstdint>
#include <string>

#include "zenith/landmark/landmark_map.hpp"

namespace zenith::map {

struct MapOffer {
  const LandmarkMap* map = nullptr;  // already valid (LandmarkMap::IsValid)
  std::string map_id;
  std::uint32_t version = 0;
  bool replace = false;
};

struct CurrentMap {
  const LandmarkMap* map = nullptr;  // nullptr: none yet
  std::string map_id;                // empty: from a file, not yet from the topic
  std::uint32_t version = 0;
};

struct MapUpdateLimits {
  double max_removed_fraction = 0.5;  // of the current map's landmarks
  double max_reference_move_m = 0.05;
};

enum class MapVerdict {
  kTake,    // use the offered map
  kSame,    // the map in use, republished: nothing to do
  kRefuse,  // never (older, another map, a version reused for other content)
  kHold,    // a drastic change without `replace`: reported, not taken
};
const char* ToString(MapVerdict verdict);

struct MapDecision {
  MapVerdict verdict = MapVerdict::kRefuse;
  std::string reason;  // for every verdict but kTake: names the map, version and rule
};

MapDecision DecideMapUpdate(const CurrentMap& current, const MapOffer& offer,
                            const MapUpdateLimits& limits = {});

}  // namespace zenith::map
