// Landmark codec: the 4 x 4 dot grid and its 12-bit ID (LANDMARK.md is the contract).
//
// Cell (x, y), x = column, y = row, both in 0..3, has bit index k = x + 4 y. A dot
// pattern is a 16-bit mask with bit k set when cell k holds a dot. Reference dots sit at
// (0,0), (3,0), (3,3); the orientation cell (0,3) is always empty; the other 12 cells
// carry the ID, which is the sum of 2^k over the data cells holding a dot.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace zenith {

struct Cell {
  int x = 0;  // column, 0..3
  int y = 0;  // row, 0..3
};

constexpr int kGridSize = 4;
constexpr int kCellCount = 16;

constexpr int BitIndex(Cell c) { return c.x + kGridSize * c.y; }
constexpr Cell CellOfBit(int k) { return Cell{k % kGridSize, k / kGridSize}; }

// Masks over bit indices.
constexpr std::uint16_t kReferenceMask = (1u << 0) | (1u << 3) | (1u << 15);  // (0,0) (3,0) (3,3)
constexpr std::uint16_t kOrientationMask = 1u << 12;                          // (0,3)
constexpr std::uint16_t kCornerMask = kReferenceMask | kOrientationMask;
constexpr std::uint16_t kDataMask = static_cast<std::uint16_t>(~kCornerMask);

constexpr int kMaxId = 0xFFFF & kDataMask;  // 28662 = 0x6FF6
constexpr int kValidIdCount = 4095;

// True when id has at least one data bit and no corner bit.
bool IsValidId(int id);

// All 4095 valid IDs in ascending order.
std::vector<int> AllValidIds();

// The reflection (x, y) -> (3 - y, 3 - x) used by mirrored installations. It maps the
// reference set and the orientation cell onto themselves and data cells onto data cells.
constexpr Cell Reflect(Cell c) { return Cell{3 - c.y, 3 - c.x}; }
std::uint16_t ReflectPattern(std::uint16_t pattern);

// The physical dot pattern of a landmark: ID bits plus the reference dots, reflected
// when the landmark type is mirrored. Precondition: IsValidId(id).
std::uint16_t EncodePattern(int id, bool mirrored);

enum class DecodeStatus {
  kOk,
  kMissingReference,  // a reference dot is absent
  kOrientationLit,    // the orientation cell holds a dot
  kNoDataBits,        // no data dot at all: not a valid ID
};
const char* ToString(DecodeStatus status);

struct DecodeResult {
  DecodeStatus status = DecodeStatus::kNoDataBits;
  int id = 0;  // valid only when status == kOk
};

// Inverse of EncodePattern: reads the ID from an observed pattern.
DecodeResult DecodePattern(std::uint16_t pattern, bool mirrored);

// Number of data cells in which two IDs differ.
int HammingDistance(int id_a, int id_b);

// Picks up to `count` valid IDs whose pairwise Hamming distance is at least
// `min_distance`, greedily in ascending order (a lexicode), so that with distance 2 one
// missed or spurious dot turns a landmark into an ID outside the set. IDs with fewer
// than `min_weight` data dots are skipped (a landmark with few dots is easier to miss).
// Returns fewer than `count` IDs when no more exist.
std::vector<int> SelectIds(int count, int min_distance, int min_weight = 1);

}  // namespace zenith
