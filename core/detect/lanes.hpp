// SSE2 helpers shared by the detection stages (private to core/detect).
#pragma once

#if defined(__SSE2__)
#include <emmintrin.h>

#include <cstdint>

namespace zenith::detect {

// A mask keeping the first n (0..16) byte lanes of a register.
inline __m128i FirstLanes(int n) {
  // 16 bytes of 0xFF then 16 of 0: the 16 bytes from 16 - n keep the first n lanes.
  alignas(16) static constexpr std::uint8_t kMasks[32] = {255, 255, 255, 255, 255, 255, 255, 255,
                                                          255, 255, 255, 255, 255, 255, 255, 255};
  return _mm_loadu_si128(reinterpret_cast<const __m128i*>(kMasks + 16 - n));
}

// The largest of the 16 unsigned bytes.
inline int MaxByte(__m128i m) {
  m = _mm_max_epu8(m, _mm_srli_si128(m, 8));
  m = _mm_max_epu8(m, _mm_srli_si128(m, 4));
  m = _mm_max_epu8(m, _mm_srli_si128(m, 2));
  m = _mm_max_epu8(m, _mm_srli_si128(m, 1));
  return _mm_cvtsi128_si32(m) & 0xFF;
}

// The sum of the two 64-bit lanes, as _mm_sad_epu8 leaves its sums.
inline long long SumOfHalves(__m128i sums) {
  alignas(16) std::int64_t halves[2];
  _mm_store_si128(reinterpret_cast<__m128i*>(halves), sums);
  return halves[0] + halves[1];
}

}  // namespace zenith::detect
#endif
