// Stage 8: ID matching.
#include "id_matching.hpp"

#include "zenith/landmark/codec.hpp"

namespace zenith::detect {

const char* MatchId(const LandmarkMap* map, const std::string& default_type_name,
                    const LandmarkType& default_type, Candidate& a) {
  Detection& d = a.detection;
  if (!map) {
    const DecodeResult decoded = DecodePattern(a.pattern, default_type.mirrored);
    if (decoded.status != DecodeStatus::kOk) return ToString(decoded.status);
    d.id = decoded.id;
    d.type = default_type_name;
    a.known = true;
    return nullptr;
  }
  int matches = 0;
  for (bool mirrored : {false, true}) {
    const DecodeResult decoded = DecodePattern(a.pattern, mirrored);
    if (decoded.status != DecodeStatus::kOk) continue;
    const MapLandmark* entry = map->Find(decoded.id);
    if (!entry || map->FindType(entry->type)->mirrored != mirrored) continue;
    ++matches;
    d.id = decoded.id;
    d.type = entry->type;
  }
  if (matches > 1) return "ambiguous: matches two map entries";
  a.known = matches == 1;
  if (a.known) return nullptr;
  const DecodeResult plain = DecodePattern(a.pattern, false);
  if (plain.status != DecodeStatus::kOk) return ToString(plain.status);
  d.id = plain.id;
  d.type = default_type_name;
  return nullptr;
}

}  // namespace zenith::detect
