#include "zenith/map/map_update.hpp"

#include <cmath>
#include <cstdio>
#include <set>

namespace zenith::map {

namespace {

bool SameLandmark(const MapLandmark& a, const MapLandmark& b) {
  return a.id == b.id && a.type == b.type && a.x_m == b.x_m && a.y_m == b.y_m && a.z_m == b.z_m &&
         a.yaw_rad == b.yaw_rad && a.roll_rad == b.roll_rad && a.pitch_rad == b.pitch_rad;
}

bool SameContent(const LandmarkMap& a, const LandmarkMap& b) {
  if (a.frame_id != b.frame_id || a.reference_id != b.reference_id ||
      a.landmarks.size() != b.landmarks.size())
    return false;
  for (std::size_t i = 0; i < a.landmarks.size(); ++i)
    if (!SameLandmark(a.landmarks[i], b.landmarks[i])) return false;
  for (const auto& [name, type] : a.landmark_types) {
    const LandmarkType* other = b.FindType(name);
    if (!other || other->pitch_m != type.pitch_m || other->dot_diameter_m != type.dot_diameter_m ||
        other->mirrored != type.mirrored)
      return false;
  }
  return a.landmark_types.size() == b.landmark_types.size();
}

std::string Fmt(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", value);
  return text;
}

// The drastic change `offered` makes to `current`, or "".
std::string DrasticChange(const LandmarkMap& current, const LandmarkMap& offered,
                          const MapUpdateLimits& limits) {
  std::size_t removed = 0;
  for (const auto& l : current.landmarks)
    if (!offered.Find(l.id)) ++removed;
  if (!current.landmarks.empty() &&
      static_cast<double>(removed) > limits.max_removed_fraction * current.landmarks.size())
    return "removes " + std::to_string(removed) + " of the " +
           std::to_string(current.landmarks.size()) + " landmarks";
  if (current.reference_id) {
    if (offered.reference_id != current.reference_id)
      return "changes the reference landmark from " + std::to_string(*current.reference_id) +
             " to " + (offered.reference_id ? std::to_string(*offered.reference_id) : "none");
    const MapLandmark* was = current.Find(*current.reference_id);
    const MapLandmark* now = offered.Find(*current.reference_id);
    const double moved_m =
        std::hypot(std::hypot(now->x_m - was->x_m, now->y_m - was->y_m), now->z_m - was->z_m);
    if (moved_m > limits.max_reference_move_m)
      return "moves the reference landmark " + std::to_string(*current.reference_id) + " by " +
             Fmt(moved_m) + " m";
  }
  std::set<std::string> used;
  for (const auto& l : current.landmarks) used.insert(l.type);
  for (const auto& name : used) {
    const LandmarkType* was = current.FindType(name);
    const LandmarkType* now = offered.FindType(name);
    if (!was || !now) continue;  // a type no longer used: its landmarks were removed
    if (now->mirrored != was->mirrored || now->pitch_m != was->pitch_m ||
        now->dot_diameter_m != was->dot_diameter_m)
      return "changes landmark type '" + name + "' (pitch, dot size or handedness)";
  }
  return "";
}

}  // namespace

const char* ToString(MapVerdict verdict) {
  switch (verdict) {
    case MapVerdict::kTake:
      return "take";
    case MapVerdict::kSame:
      return "same";
    case MapVerdict::kRefuse:
      return "refuse";
    case MapVerdict::kHold:
      return "hold";
  }
  return "?";
}

MapDecision DecideMapUpdate(const CurrentMap& current, const MapOffer& offer,
                            const MapUpdateLimits& limits) {
  const std::string which = "map '" + offer.map_id + "' version " + std::to_string(offer.version);
  if (offer.map_id.empty())
    return {MapVerdict::kRefuse, "map version " + std::to_string(offer.version) + ": no map_id"};
  if (!current.map) return {MapVerdict::kTake, ""};
  const bool same_map = current.map_id.empty() || offer.map_id == current.map_id;
  if (!same_map && !offer.replace)
    return {MapVerdict::kRefuse, which + ": not the map followed ('" + current.map_id +
                                     "'); a switch needs the replace flag"};
  if (same_map && !current.map_id.empty() && !offer.replace) {
    if (offer.version < current.version)
      return {MapVerdict::kRefuse,
              which + ": older than the version in use, " + std::to_string(current.version)};
    if (offer.version == current.version)
      return SameContent(*current.map, *offer.map)
                 ? MapDecision{MapVerdict::kSame, which + ": the map in use, republished"}
                 : MapDecision{MapVerdict::kRefuse,
                               which + ": the version in use, with other content"};
  }
  if (!offer.replace) {
    const std::string change = DrasticChange(*current.map, *offer.map, limits);
    if (!change.empty())
      return {MapVerdict::kHold,
              which + " " + change + "; held back (publish it with replace to take it)"};
  }
  return {MapVerdict::kTake, ""};
}

}  // namespace zenith::map
