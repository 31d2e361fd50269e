// SSE2 helpers shared by the detection stages (private to core/detect).
#pragma once

#include "simd.hpp"
#if defined(ZENITH_SSE2)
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

// The sum of the two 64-bit lanes, as _mm_sad_epu8 leaves its sums (in registers: a
// store and narrower loads would wait on store forwarding).
inline long long SumOfHalves(__m128i sums) {
  return _mm_cvtsi128_si64(_mm_add_epi64(sums, _mm_unpackhi_epi64(sums, sums)));
}

// The sum of the four 32-bit lanes.
inline int SumOfQuarters(__m128i sums) {
  sums = _mm_add_epi32(sums, _mm_shuffle_epi32(sums, _MM_SHUFFLE(1, 0, 3, 2)));
  sums = _mm_add_epi32(sums, _mm_shuffle_epi32(sums, _MM_SHUFFLE(2, 3, 0, 1)));
  return _mm_cvtsi128_si32(sums);
}

// Sums over the rows of a window of the values, of w = max(value - background, 0), of
// w * u and of w * v, sixteen pixels a step, the last step of a row masked. The sums stay
// in registers until read; u is counted from `base` (the window's first column) so that
// 16-bit lanes hold it.
class ExcessSums {
 public:
  ExcessSums(int background, int base)
      : background_(_mm_set1_epi8(static_cast<char>(background))), base_(base) {}

  // Adds row[u, end) of image row v; reads stay within the row's `cols` pixels. Returns
  // the first column not added (`end`, unless the row's end is near).
  int AddRow(const std::uint8_t* row, int u, int end, int cols, int v) {
    const __m128i zero = _mm_setzero_si128();
    const __m128i lanes_lo = _mm_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7);
    const __m128i lanes_hi = _mm_setr_epi16(8, 9, 10, 11, 12, 13, 14, 15);
    const __m128i row_v = _mm_set1_epi32(v);
    __m128i wi = zero;  // 32-bit sums of w * (u - base) for this row, at most 2^31
    for (; u < end && u + 16 <= cols; u += 16) {
      // Masked lanes are 0, and so is their excess.
      const __m128i x = _mm_and_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(row + u)),
                                      FirstLanes(end - u < 16 ? end - u : 16));
      const __m128i w = _mm_subs_epu8(x, background_);
      const __m128i w_sums = _mm_sad_epu8(w, zero);  // in the low 16 bits of each half
      values_ = _mm_add_epi64(values_, _mm_sad_epu8(x, zero));
      w_ = _mm_add_epi64(w_, w_sums);
      wv_ = _mm_add_epi64(wv_, _mm_mul_epu32(w_sums, row_v));
      const __m128i offset = _mm_set1_epi16(static_cast<short>(u - base_));
      wi = _mm_add_epi32(
          wi, _mm_add_epi32(
                  _mm_madd_epi16(_mm_unpacklo_epi8(w, zero), _mm_add_epi16(offset, lanes_lo)),
                  _mm_madd_epi16(_mm_unpackhi_epi8(w, zero), _mm_add_epi16(offset, lanes_hi))));
      count_ += end - u < 16 ? end - u : 16;
    }
    // Widened to 64 bits in the lanes (the products are not negative); summed at the end.
    wi_lo_ = _mm_add_epi64(wi_lo_, _mm_unpacklo_epi32(wi, zero));
    wi_hi_ = _mm_add_epi64(wi_hi_, _mm_unpackhi_epi32(wi, zero));
    return u < end ? u : end;
  }

  // Adds row[u, end) of image row v with one load of the 16 bytes from `base`, for
  // base <= u and end <= base + 16, all 16 readable. Its w * (u - base) sums stay in 32-bit
  // lanes across rows (at most 2 * 255 * 15 a row each).
  void AddSpan(const std::uint8_t* row, int u, int end, int v) {
    const __m128i zero = _mm_setzero_si128();
    const __m128i x =
        _mm_and_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(row + base_)),
                      _mm_andnot_si128(FirstLanes(u - base_), FirstLanes(end - base_)));
    const __m128i w = _mm_subs_epu8(x, background_);
    const __m128i w_sums = _mm_sad_epu8(w, zero);
    values_ = _mm_add_epi64(values_, _mm_sad_epu8(x, zero));
    w_ = _mm_add_epi64(w_, w_sums);
    wv_ = _mm_add_epi64(wv_, _mm_mul_epu32(w_sums, _mm_set1_epi32(v)));
    span_wi_ = _mm_add_epi32(
        span_wi_, _mm_add_epi32(_mm_madd_epi16(_mm_unpacklo_epi8(w, zero),
                                               _mm_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7)),
                                _mm_madd_epi16(_mm_unpackhi_epi8(w, zero),
                                               _mm_setr_epi16(8, 9, 10, 11, 12, 13, 14, 15))));
    count_ += end > u ? end - u : 0;
  }

  long long values() const { return SumOfHalves(values_); }
  long long count() const { return count_; }
  long long w() const { return SumOfHalves(w_); }
  long long wu() const {
    const __m128i zero = _mm_setzero_si128();
    const __m128i wi = _mm_add_epi64(
        _mm_add_epi64(wi_lo_, wi_hi_),
        _mm_add_epi64(_mm_unpacklo_epi32(span_wi_, zero), _mm_unpackhi_epi32(span_wi_, zero)));
    return SumOfHalves(wi) + static_cast<long long>(base_) * w();
  }
  long long wv() const { return SumOfHalves(wv_); }

 private:
  __m128i background_;
  int base_;
  __m128i values_ = _mm_setzero_si128(), w_ = _mm_setzero_si128(), wv_ = _mm_setzero_si128();
  __m128i wi_lo_ = _mm_setzero_si128(), wi_hi_ = _mm_setzero_si128();
  __m128i span_wi_ = _mm_setzero_si128();
  long long count_ = 0;
};

}  // namespace zenith::detect
#endif
