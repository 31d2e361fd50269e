#include "zenith/landmark/codec.hpp"

#include <bitset>
#include <cassert>

namespace zenith {

bool IsValidId(int id) {
  return id > 0 && id <= 0xFFFF && (id & kCornerMask) == 0 && (id & kDataMask) != 0;
}

std::vector<int> AllValidIds() {
  std::vector<int> ids;
  ids.reserve(kValidIdCount);
  for (int id = 1; id <= kMaxId; ++id) {
    if (IsValidId(id)) ids.push_back(id);
  }
  return ids;
}

std::uint16_t ReflectPattern(std::uint16_t pattern) {
  std::uint16_t reflected = 0;
  for (int k = 0; k < kCellCount; ++k) {
    if (pattern & (1u << k))
      reflected |= static_cast<std::uint16_t>(1u << BitIndex(Reflect(CellOfBit(k))));
  }
  return reflected;
}

std::uint16_t EncodePattern(int id, bool mirrored) {
  assert(IsValidId(id));
  const auto pattern = static_cast<std::uint16_t>(id | kReferenceMask);
  return mirrored ? ReflectPattern(pattern) : pattern;
}

const char* ToString(DecodeStatus status) {
  switch (status) {
    case DecodeStatus::kOk:
      return "ok";
    case DecodeStatus::kMissingReference:
      return "missing reference dot";
    case DecodeStatus::kOrientationLit:
      return "orientation cell lit";
    case DecodeStatus::kNoDataBits:
      return "no data dot";
  }
  return "unknown";
}

DecodeResult DecodePattern(std::uint16_t pattern, bool mirrored) {
  const std::uint16_t canonical = mirrored ? ReflectPattern(pattern) : pattern;
  if ((canonical & kReferenceMask) != kReferenceMask) return {DecodeStatus::kMissingReference, 0};
  if (canonical & kOrientationMask) return {DecodeStatus::kOrientationLit, 0};
  const int id = canonical & kDataMask;
  if (id == 0) return {DecodeStatus::kNoDataBits, 0};
  return {DecodeStatus::kOk, id};
}

int HammingDistance(int id_a, int id_b) {
  return static_cast<int>(
      std::bitset<16>(static_cast<unsigned>((id_a ^ id_b) & kDataMask)).count());
}

std::vector<int> SelectIds(int count, int min_distance, int min_weight) {
  std::vector<int> chosen;
  if (count <= 0) return chosen;
  for (int id : AllValidIds()) {
    if (HammingDistance(id, 0) < min_weight) continue;
    bool far_enough = true;
    for (int other : chosen) {
      if (HammingDistance(id, other) < min_distance) {
        far_enough = false;
        break;
      }
    }
    if (!far_enough) continue;
    chosen.push_back(id);
    if (static_cast<int>(chosen.size()) == count) break;
  }
  return chosen;
}

}  // namespace zenith
