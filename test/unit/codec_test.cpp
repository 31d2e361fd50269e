// Landmark codec: the whole ID space, every single-dot error, mirroring, ID selection.
#include "zenith/landmark/codec.hpp"

#include <gtest/gtest.h>

#include <set>

namespace zenith {
namespace {

TEST(Codec, ThereAre4095ValidIds) {
  const auto ids = AllValidIds();
  ASSERT_EQ(ids.size(), 4095u);
  EXPECT_EQ(ids.front(), 2);
  EXPECT_EQ(ids.back(), 0x6FF6);  // 28662, the largest StarGazer-style ID
  for (int id : ids) {
    EXPECT_EQ(id & kCornerMask, 0) << id;
  }
}

TEST(Codec, CornerBitsAndZeroAreInvalid) {
  for (int corner : {1, 8, 4096, 32768}) {
    EXPECT_FALSE(IsValidId(corner));
    EXPECT_FALSE(IsValidId(corner | 2));
  }
  EXPECT_FALSE(IsValidId(0));
  EXPECT_FALSE(IsValidId(-2));
  EXPECT_FALSE(IsValidId(1 << 16));
}

TEST(Codec, BitIndexIsXPlusFourY) {
  EXPECT_EQ(BitIndex({0, 0}), 0);
  EXPECT_EQ(BitIndex({3, 0}), 3);
  EXPECT_EQ(BitIndex({0, 3}), 12);
  EXPECT_EQ(BitIndex({3, 3}), 15);
  EXPECT_EQ(BitIndex({2, 1}), 6);
  for (int k = 0; k < 16; ++k) EXPECT_EQ(BitIndex(CellOfBit(k)), k);
}

TEST(Codec, EveryIdRoundTripsPlainAndMirrored) {
  for (int id : AllValidIds()) {
    for (bool mirrored : {false, true}) {
      const std::uint16_t pattern = EncodePattern(id, mirrored);
      EXPECT_EQ(pattern & kReferenceMask, kReferenceMask);
      EXPECT_EQ(pattern & kOrientationMask, 0);
      const DecodeResult r = DecodePattern(pattern, mirrored);
      ASSERT_EQ(r.status, DecodeStatus::kOk) << id;
      EXPECT_EQ(r.id, id);
    }
  }
}

TEST(Codec, ReflectionIsAnInvolutionFixingCorners) {
  for (int k = 0; k < 16; ++k) {
    const Cell c = CellOfBit(k);
    const Cell r = Reflect(Reflect(c));
    EXPECT_EQ(BitIndex(r), k);
  }
  EXPECT_EQ(ReflectPattern(kReferenceMask), kReferenceMask);
  EXPECT_EQ(ReflectPattern(kOrientationMask), kOrientationMask);
  EXPECT_EQ(BitIndex(Reflect({1, 0})), BitIndex({3, 2}));
}

TEST(Codec, MirroredPatternDiffersForAsymmetricIds) {
  // Cell (1,0) reflects to (3,2): bit 1 -> bit 11.
  EXPECT_EQ(EncodePattern(1 << 1, true), kReferenceMask | (1 << 11));
}

// Every one-dot deletion and addition: either rejected, or decoded to an ID at Hamming
// distance exactly one (which is why installations use IDs at distance >= 2).
TEST(Codec, EverySingleDotErrorIsRejectedOrAtDistanceOne) {
  int rejected = 0, decoded = 0;
  for (int id : AllValidIds()) {
    const std::uint16_t pattern = EncodePattern(id, false);
    for (int k = 0; k < 16; ++k) {
      const auto corrupted = static_cast<std::uint16_t>(pattern ^ (1u << k));
      const DecodeResult r = DecodePattern(corrupted, false);
      if ((1u << k) & kReferenceMask) {
        EXPECT_EQ(r.status, DecodeStatus::kMissingReference);
      } else if ((1u << k) & kOrientationMask) {
        EXPECT_EQ(r.status, DecodeStatus::kOrientationLit);
      } else if (r.status == DecodeStatus::kOk) {
        EXPECT_EQ(HammingDistance(r.id, id), 1);
      } else {
        EXPECT_EQ(r.status, DecodeStatus::kNoDataBits);  // the only data dot was deleted
        EXPECT_EQ(HammingDistance(id, 0), 1);
      }
      (r.status == DecodeStatus::kOk ? decoded : rejected)++;
    }
  }
  EXPECT_EQ(decoded + rejected, 4095 * 16);
}

TEST(Codec, SelectedIdsWithDistanceTwoSurviveEverySingleDotError) {
  const auto ids = SelectIds(2048, 2);
  ASSERT_EQ(ids.size(), 2048u);  // the even-weight code is the largest with distance 2
  const std::set<int> chosen(ids.begin(), ids.end());
  for (int id : ids) {
    const std::uint16_t pattern = EncodePattern(id, false);
    for (int k = 0; k < 16; ++k) {
      const DecodeResult r = DecodePattern(static_cast<std::uint16_t>(pattern ^ (1u << k)), false);
      if (r.status == DecodeStatus::kOk) {
        EXPECT_EQ(chosen.count(r.id), 0u) << id << " bit " << k;
      }
    }
  }
  for (std::size_t i = 0; i < ids.size(); i += 37) {
    for (std::size_t j = i + 1; j < ids.size(); j += 41)
      EXPECT_GE(HammingDistance(ids[i], ids[j]), 2);
  }
}

TEST(Codec, SelectIdsRespectsCountDistanceAndWeight) {
  EXPECT_EQ(SelectIds(10, 3).size(), 10u);
  const auto heavy = SelectIds(50, 2, 4);
  ASSERT_EQ(heavy.size(), 50u);
  for (int id : heavy) EXPECT_GE(HammingDistance(id, 0), 4);
  EXPECT_TRUE(SelectIds(0, 2).empty());
  EXPECT_LT(SelectIds(4095, 12).size(), 3u);  // distance 12 needs complementary patterns
}

}  // namespace
}  // namespace zenith
