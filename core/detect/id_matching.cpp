// Stage 8: ID matching.
#include "id_matching.hpp"

#include "zenith/landmark/codec.hpp"

namespace zenith::detect {

const char* MatchId(const LandmarkMap* map, const std::string& default_type_name,
                    const LandmarkType& default_type, Candidate& a) {
  Detection& d = a.detection;
  if (!map) {
    if (a.uncertain) return "uncertain cell";
    const DecodeResult decoded = DecodePattern(a.pattern, default_type.mirrored);
    if (decoded.status != DecodeStatus::kOk) return ToString(decoded.status);
    d.id = decoded.id;
    d.type = default_type_name;
    a.known = true;
    return nullptr;
  }
  // An uncertain cell gives two readings, empty and lit; each is decoded under the
  // handedness of each type.
  int matches = 0;
  std::uint16_t matched_pattern = a.pattern;
  const std::uint16_t readings[2] = {a.pattern,
                                     static_cast<std::uint16_t>(a.pattern | a.uncertain)};
  for (int r = 0; r < (a.uncertain ? 2 : 1); ++r) {
    for (bool mirrored : {false, true}) {
      const DecodeResult decoded = DecodePattern(readings[r], mirrored);
      if (decoded.status != DecodeStatus::kOk) continue;
      const MapLandmark* entry = map->Find(decoded.id);
      if (!entry || map->FindType(entry->type)->mirrored != mirrored) continue;
      ++matches;
      d.id = decoded.id;
      d.type = entry->type;
      matched_pattern = readings[r];
    }
  }
  if (matches > 1) return a.uncertain ? "uncertain cell" : "ambiguous: matches two map entries";
  a.known = matches == 1;
  if (a.uncertain && !a.known) return "uncertain cell";
  if (a.known) {
    a.pattern = matched_pattern;
    return nullptr;
  }
  const DecodeResult plain = DecodePattern(a.pattern, false);
  if (plain.status != DecodeStatus::kOk) return ToString(plain.status);
  d.id = plain.id;
  d.type = default_type_name;
  return nullptr;
}

}  // namespace zenith::detect
