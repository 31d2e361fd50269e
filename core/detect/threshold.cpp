// Stage 1: global level from a sparse histogram, SIMD tile maxima, local levels for the
// active tiles.
#include "zenith/detect/threshold.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#if defined(__SSE2__) || defined(__x86_64__)
#include <immintrin.h>
#endif

namespace zenith::detect {

bool ThresholdOptions::IsValid(std::string* why) const {
  auto fail = [why](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (!std::isfinite(fixed_level_dn) || fixed_level_dn < 1)
    return fail("fixed_level_dn must be >= 1");
  if (!(min_contrast_fraction > 0.0 && min_contrast_fraction < 1.0)) {
    return fail("min_contrast_fraction must be in (0, 1)");
  }
  if (!(noise_k >= 0.0)) return fail("noise_k must be >= 0");
  if (tile_px < 16 || tile_px % 16 != 0 || tile_px > 256) {
    return fail("tile_px must be a multiple of 16 in 16..256");
  }
  if (sample_stride < 1 || sample_stride > tile_px)
    return fail("sample_stride must be in 1..tile_px");
  return true;
}

namespace {

// Maximum of every tile in one pass over the image, row by row (sequential reads): the
// element-wise maximum of each 16-pixel column chunk over the tile's rows, then one
// horizontal maximum per chunk. A tile is a whole number of chunks (tile_px % 16 == 0).
template <typename T>
void TileMaximaScalar(const cv::Mat& image, int tile, int tiles_x, int tiles_y,
                      std::vector<int>& tile_max) {
  tile_max.assign(static_cast<std::size_t>(tiles_x) * tiles_y, 0);
  for (int v = 0; v < image.rows; ++v) {
    const T* row = image.ptr<T>(v);
    int* row_max = tile_max.data() + (v / tile) * tiles_x;
    for (int u = 0; u < image.cols; ++u) {
      int& slot = row_max[u / tile];
      slot = std::max<int>(slot, row[u]);
    }
  }
}

#if defined(__SSE2__) || defined(__x86_64__)
// acc[i] = max(acc[i], row[i]) for the first `n` pixels (n a multiple of the step).
void RowMaxSse2(const std::uint8_t* row, std::uint8_t* acc, int n) {
  for (int i = 0; i < n; i += 16) {
    const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + i));
    __m128i* slot = reinterpret_cast<__m128i*>(acc + i);
    _mm_storeu_si128(slot, _mm_max_epu8(_mm_loadu_si128(slot), x));
  }
}
__attribute__((target("avx2"))) void RowMaxAvx2(const std::uint8_t* row, std::uint8_t* acc, int n) {
  for (int i = 0; i < n; i += 32) {
    const __m256i x = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(row + i));
    __m256i* slot = reinterpret_cast<__m256i*>(acc + i);
    _mm256_storeu_si256(slot, _mm256_max_epu8(_mm256_loadu_si256(slot), x));
  }
}

// 16-bit: SSE2 has no unsigned 16-bit maximum; max(a, b) = (a -sat b) + b.
void RowMax16Sse2(const std::uint16_t* row, std::uint16_t* acc, int n) {
  for (int i = 0; i < n; i += 8) {
    const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + i));
    __m128i* slot = reinterpret_cast<__m128i*>(acc + i);
    const __m128i m = _mm_loadu_si128(slot);
    _mm_storeu_si128(slot, _mm_add_epi16(_mm_subs_epu16(x, m), m));
  }
}

// The maxima of each column over a tile's rows, a SIMD step at a time (8-bit: 32 pixels
// with AVX2 when the machine has it, the build targets any x86-64; else 16), then the
// maximum of each tile's columns.
template <typename T>
void TileMaximaSimd(const cv::Mat& image, int tile, int tiles_x, int tiles_y,
                    std::vector<int>& tile_max) {
  void (*row_max_of)(const T*, T*, int);
  int step;
  if constexpr (sizeof(T) == 1) {
    static const bool avx2 = __builtin_cpu_supports("avx2");
    row_max_of = avx2 ? &RowMaxAvx2 : &RowMaxSse2;
    step = avx2 ? 32 : 16;
  } else {
    row_max_of = &RowMax16Sse2;
    step = 8;
  }
  tile_max.assign(static_cast<std::size_t>(tiles_x) * tiles_y, 0);
  const int whole = image.cols / step * step;  // columns the SIMD steps cover
  std::vector<T> acc(static_cast<std::size_t>(whole) + 32);
  for (int ty = 0; ty < tiles_y; ++ty) {
    const int v0 = ty * tile, v_end = std::min(image.rows, (ty + 1) * tile);
    std::fill(acc.begin(), acc.end(), 0);
    for (int v = v0; v < v_end; ++v) row_max_of(image.ptr<T>(v), acc.data(), whole);
    int* row_max = tile_max.data() + ty * tiles_x;
    if constexpr (sizeof(T) == 1) {
      // One horizontal maximum per 16 columns (a tile is a whole number of them).
      for (int u = 0; u < whole; u += 16) {
        __m128i m = _mm_loadu_si128(reinterpret_cast<const __m128i*>(acc.data() + u));
        m = _mm_max_epu8(m, _mm_srli_si128(m, 8));
        m = _mm_max_epu8(m, _mm_srli_si128(m, 4));
        m = _mm_max_epu8(m, _mm_srli_si128(m, 2));
        m = _mm_max_epu8(m, _mm_srli_si128(m, 1));
        int& slot = row_max[u / tile];
        slot = std::max(slot, _mm_cvtsi128_si32(m) & 0xFF);
      }
    } else {
      for (int tx = 0; tx * tile < whole; ++tx) {
        const T* begin = acc.data() + tx * tile;
        const T* end = begin + std::min(tile, whole - tx * tile);
        row_max[tx] = std::max<int>(row_max[tx], *std::max_element(begin, end));
      }
    }
    for (int v = v0; v < v_end; ++v) {  // columns past the last whole step
      const T* row = image.ptr<T>(v);
      for (int u = whole; u < image.cols; ++u) {
        int& slot = row_max[u / tile];
        slot = std::max<int>(slot, row[u]);
      }
    }
  }
}
#endif

template <typename T>
void TileMaxima(const cv::Mat& image, int tile, int tiles_x, int tiles_y,
                std::vector<int>& tile_max) {
#if defined(__SSE2__) || defined(__x86_64__)
  TileMaximaSimd<T>(image, tile, tiles_x, tiles_y, tile_max);
#else
  TileMaximaScalar<T>(image, tile, tiles_x, tiles_y, tile_max);
#endif
}

template <typename T>
double TileMedian(const cv::Mat& image, int tx, int ty, int tile, int stride) {
  std::array<int, 64> samples{};  // tile_px <= 256 and stride >= tile/8 is not assumed:
  int n = 0;                      // keep at most 64 evenly spread samples
  const int v_end = std::min(image.rows, (ty + 1) * tile),
            u_end = std::min(image.cols, (tx + 1) * tile);
  const int step = std::max(stride, tile / 8);
  for (int v = ty * tile + step / 2; v < v_end && n < 64; v += step) {
    const T* row = image.ptr<T>(v);
    for (int u = tx * tile + step / 2; u < u_end && n < 64; u += step) {
      // Insertion into the sorted prefix.
      int value = row[u], i = n++;
      while (i > 0 && samples[i - 1] > value) {
        samples[i] = samples[i - 1];
        --i;
      }
      samples[i] = value;
    }
  }
  if (n == 0) return image.ptr<T>(ty * tile)[tx * tile];
  return samples[n / 2];
}

template <typename T>
ThresholdResult Compute(const cv::Mat& image, const ThresholdOptions& options) {
  ThresholdResult result;
  const int tile = options.tile_px;
  result.tile_px = tile;
  result.tiles_x = std::max(1, (image.cols + tile - 1) / tile);
  result.tiles_y = std::max(1, (image.rows + tile - 1) / tile);
  const int n = result.tiles_x * result.tiles_y;
  const bool is16 = sizeof(T) == 2;

  // Global statistics from a sparse subsample.
  const int shift = is16 ? 4 : 0;
  const int bins = is16 ? 4096 : 256;
  // Four interleaved histograms: a background repeats the same bin, and one histogram
  // would wait on its own last increment.
  std::vector<int> partial(4 * bins, 0);
  long long total = 0;
  int max_sample = 0;
  // About 2000 samples whatever the resolution: plenty for a median and its spread.
  const int s =
      std::max(2 * options.sample_stride,
               static_cast<int>(std::sqrt(image.rows * static_cast<double>(image.cols) / 2048)));
  for (int v = s / 2; v < image.rows; v += s) {
    const T* row = image.ptr<T>(v);
    int k = 0;
    for (int u = s / 2; u < image.cols; u += s, k = (k + 1) & 3) {
      ++partial[k * bins + (row[u] >> shift)];
      max_sample = std::max<int>(max_sample, row[u]);
      ++total;
    }
  }
  std::vector<int> histogram(bins, 0);
  for (int k = 0; k < 4; ++k)
    for (int i = 0; i < bins; ++i) histogram[i] += partial[k * bins + i];
  if (total == 0 && !image.empty()) {
    ++histogram[image.ptr<T>(0)[0] >> shift];
    total = 1;
  }
  long long cumulative = 0;
  int median_bin = 0;
  for (; median_bin < static_cast<int>(histogram.size()) - 1; ++median_bin) {
    cumulative += histogram[median_bin];
    if (2 * cumulative >= total) break;
  }
  long long inside = histogram[median_bin];
  int r = 0;
  while (2 * inside < total && r < static_cast<int>(histogram.size())) {
    ++r;
    if (median_bin - r >= 0) inside += histogram[median_bin - r];
    if (median_bin + r < static_cast<int>(histogram.size())) inside += histogram[median_bin + r];
  }
  const double bin = is16 ? 16.0 : 1.0;
  result.background_dn = (median_bin + (is16 ? 0.5 : 0.0)) * bin;
  // Quantisation makes the MAD of clean 8-bit noise 0 or 1 DN: at least half a DN.
  result.noise_dn = 1.4826 * std::max(0.5, static_cast<double>(r)) * bin;
  result.full_scale_dn = !is16                ? 255.0
                         : max_sample <= 1023 ? 1023.0
                         : max_sample <= 4095 ? 4095.0
                                              : 65535.0;
  const double contrast = std::max(options.min_contrast_fraction * result.full_scale_dn,
                                   options.noise_k * result.noise_dn);
  const bool fixed = options.mode == ThresholdOptions::Mode::kFixed;
  result.level_dn =
      std::clamp(fixed ? options.fixed_level_dn : std::ceil(result.background_dn + contrast), 1.0,
                 result.full_scale_dn);

  std::vector<int> tile_max;
  TileMaxima<T>(image, tile, result.tiles_x, result.tiles_y, tile_max);
  result.tile_active.assign(n, 0);
  result.tile_level_dn.assign(n, static_cast<int>(result.level_dn));
  result.tile_background_dn.assign(n, static_cast<float>(result.background_dn));
  // Medians of the active tiles; an inactive tile has no pixel at the global level, so
  // the global background stands in for it in its neighbours' windows.
  std::vector<double> median(n, result.background_dn);
  if (!fixed) {
    for (int i = 0; i < n; ++i) {
      if (tile_max[i] >= result.level_dn) {
        median[i] = TileMedian<T>(image, i % result.tiles_x, i / result.tiles_x, tile,
                                  options.sample_stride);
      }
    }
  }
  const auto tile_median = [&](int tx, int ty) { return median[ty * result.tiles_x + tx]; };
  for (int ty = 0; ty < result.tiles_y; ++ty) {
    for (int tx = 0; tx < result.tiles_x; ++tx) {
      const int i = ty * result.tiles_x + tx;
      if (tile_max[i] < result.level_dn) continue;
      result.tile_active[i] = 1;
      if (fixed) continue;
      std::array<double, 9> window{};
      int count = 0;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = tx + dx, y = ty + dy;
          if (x >= 0 && y >= 0 && x < result.tiles_x && y < result.tiles_y)
            window[count++] = tile_median(x, y);
        }
      }
      std::nth_element(window.begin(), window.begin() + count / 2, window.begin() + count);
      const double background = window[count / 2];
      result.tile_background_dn[i] = static_cast<float>(background);
      // Never below the global level; saturated pixels are always bright, so a lamp
      // stays one blob across tiles.
      result.tile_level_dn[i] = static_cast<int>(std::clamp(
          std::max(result.level_dn, std::ceil(background + contrast)), 1.0, result.full_scale_dn));
    }
  }
  return result;
}

}  // namespace

ThresholdResult ComputeThreshold(const cv::Mat& image, const ThresholdOptions& options) {
  if (image.depth() == CV_16U) return Compute<std::uint16_t>(image, options);
  return Compute<std::uint8_t>(image, options);
}

}  // namespace zenith::detect
