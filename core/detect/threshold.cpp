// Stage 1: global level from a sparse histogram, active tiles marked in one SIMD pass, local
// levels for the active tiles.
#include "zenith/detect/threshold.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "simd.hpp"
#if defined(ZENITH_SSE2)
#include <immintrin.h>
#endif

#include "median_network.hpp"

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
  if (!(slope_min_climb_fraction > 0.0 && slope_max_rms_fraction >= 0.0 &&
        slope_max_samples_off >= 0))
    return fail(
        "slope_min_climb_fraction must be > 0, slope_max_rms_fraction and "
        "slope_max_samples_off >= 0");
  return true;
}

namespace {

// Marks the tiles holding a pixel at or above `level`, in one pass over the image. The
// pass goes a tile row at a time and, within it, a block of columns at a time: the
// block's column maxima over the tile row's rows stay in registers, and one comparison
// with the level at the end marks the block's tiles. A tile is a whole number of 16-pixel
// steps (tile_px % 16 == 0), so a step never straddles two tiles.
template <typename T>
void MarkColumns(const T* row0, std::size_t step_bytes, int rows, int u_begin, int u_end, int level,
                 int tile, std::uint8_t* active) {
  for (int u = u_begin; u < u_end; ++u) {
    for (int v = 0; v < rows && !active[u / tile]; ++v) {
      const T* row =
          reinterpret_cast<const T*>(reinterpret_cast<const std::uint8_t*>(row0) + v * step_bytes);
      if (row[u] >= level) active[u / tile] = 1;
    }
  }
}

#if defined(ZENITH_SSE2)
// 8-bit, 64 columns a block in four SSE2 registers, from column u. Returns the first
// column not done.
int MarkTiles8Sse2(const std::uint8_t* row0, std::size_t step_bytes, int rows, int u, int cols,
                   int level, int tile, std::uint8_t* active) {
  const __m128i lv = _mm_set1_epi8(static_cast<char>(level)), zero = _mm_setzero_si128();
  // One bit per 16 columns: set when some column of the step reaches the level.
  const auto bright = [&](__m128i m) {
    return _mm_movemask_epi8(_mm_cmpeq_epi8(_mm_subs_epu8(lv, m), zero)) != 0;
  };
  for (; u + 64 <= cols; u += 64) {
    __m128i m0 = zero, m1 = zero, m2 = zero, m3 = zero;
    const std::uint8_t* p = row0 + u;
    for (int v = 0; v < rows; ++v, p += step_bytes) {
      m0 = _mm_max_epu8(m0, _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
      m1 = _mm_max_epu8(m1, _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16)));
      m2 = _mm_max_epu8(m2, _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 32)));
      m3 = _mm_max_epu8(m3, _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 48)));
    }
    if (bright(m0)) active[u / tile] = 1;
    if (bright(m1)) active[(u + 16) / tile] = 1;
    if (bright(m2)) active[(u + 32) / tile] = 1;
    if (bright(m3)) active[(u + 48) / tile] = 1;
  }
  for (; u + 16 <= cols; u += 16) {
    __m128i m = zero;
    const std::uint8_t* p = row0 + u;
    for (int v = 0; v < rows; ++v, p += step_bytes)
      m = _mm_max_epu8(m, _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
    if (bright(m)) active[u / tile] = 1;
  }
  return u;
}

// The same with AVX2, 128 columns a block, for machines that have it (the build targets
// any x86-64).
__attribute__((target("avx2"))) int MarkTiles8Avx2(const std::uint8_t* row0, std::size_t step_bytes,
                                                   int rows, int cols, int level, int tile,
                                                   std::uint8_t* active) {
  const __m256i lv = _mm256_set1_epi8(static_cast<char>(level)), zero = _mm256_setzero_si256();
  int u = 0;
  for (; u + 128 <= cols; u += 128) {
    __m256i m[4] = {zero, zero, zero, zero};
    const std::uint8_t* p = row0 + u;
    for (int v = 0; v < rows; ++v, p += step_bytes) {
      for (int k = 0; k < 4; ++k)
        m[k] = _mm256_max_epu8(m[k], _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p) + k));
    }
    // Bits 0-15 and 16-31 of each mask: the two 16-column steps of a register.
    for (int k = 0; k < 4; ++k) {
      const unsigned bits = static_cast<unsigned>(
          _mm256_movemask_epi8(_mm256_cmpeq_epi8(_mm256_subs_epu8(lv, m[k]), zero)));
      if (bits & 0xFFFFu) active[(u + 32 * k) / tile] = 1;
      if (bits >> 16) active[(u + 32 * k + 16) / tile] = 1;
    }
  }
  return u;
}

// 16-bit, 32 columns a block. SSE2 has no unsigned 16-bit maximum, but max(a, b) =
// (a -sat b) + b.
int MarkTiles16Sse2(const std::uint16_t* row0, std::size_t step_bytes, int rows, int cols,
                    int level, int tile, std::uint8_t* active) {
  const __m128i lv = _mm_set1_epi16(static_cast<short>(level)), zero = _mm_setzero_si128();
  const auto max16 = [](__m128i a, __m128i b) { return _mm_add_epi16(_mm_subs_epu16(a, b), b); };
  const auto bright = [&](__m128i m) {
    return _mm_movemask_epi8(_mm_cmpeq_epi16(_mm_subs_epu16(lv, m), zero)) != 0;
  };
  int u = 0;
  for (; u + 32 <= cols; u += 32) {
    __m128i m0 = zero, m1 = zero, m2 = zero, m3 = zero;
    const std::uint8_t* p = reinterpret_cast<const std::uint8_t*>(row0 + u);
    for (int v = 0; v < rows; ++v, p += step_bytes) {
      m0 = max16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)), m0);
      m1 = max16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16)), m1);
      m2 = max16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 32)), m2);
      m3 = max16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 48)), m3);
    }
    // Steps of 16 columns: registers 0-1 and 2-3.
    if (bright(m0) || bright(m1)) active[u / tile] = 1;
    if (bright(m2) || bright(m3)) active[(u + 16) / tile] = 1;
  }
  return u;
}
#endif

template <typename T>
void MarkActiveTiles(const cv::Mat& image, int level, int tile, int tiles_x,
                     std::vector<std::uint8_t>& active) {
  for (int v0 = 0; v0 < image.rows; v0 += tile) {
    const int rows = std::min(tile, image.rows - v0);
    const T* row0 = image.ptr<T>(v0);
    std::uint8_t* tile_row = active.data() + (v0 / tile) * tiles_x;
    int done = 0;
#if defined(ZENITH_SSE2)
    if constexpr (sizeof(T) == 1) {
      static const bool avx2 = __builtin_cpu_supports("avx2");
      if (avx2) done = MarkTiles8Avx2(row0, image.step, rows, image.cols, level, tile, tile_row);
      done = MarkTiles8Sse2(row0, image.step, rows, done, image.cols, level, tile, tile_row);
    } else {
      done = MarkTiles16Sse2(row0, image.step, rows, image.cols, level, tile, tile_row);
    }
#endif
    MarkColumns<T>(row0, image.step, rows, done, image.cols, level, tile, tile_row);
  }
}

// A tile: its index in the row-major tile arrays, its column and its row.
struct TileAt {
  int i, tx, ty;
};

// Calls visit(u, v, value) for a tile's median samples: every step-th pixel of every
// step-th row from step / 2, step = max(stride, tile / 8), at most 64 of them.
template <typename T, typename Visit>
void ForEachTileSample(const cv::Mat& image, int tx, int ty, int tile, int stride, Visit visit) {
  const int v_end = std::min(image.rows, (ty + 1) * tile),
            u_end = std::min(image.cols, (tx + 1) * tile);
  const int step = std::max(stride, tile / 8);
  int n = 0;
  for (int v = ty * tile + step / 2; v < v_end && n < 64; v += step) {
    const T* row = image.ptr<T>(v);
    for (int u = tx * tile + step / 2; u < u_end && n < 64; u += step, ++n) visit(u, v, row[u]);
  }
}

template <typename T>
double TileMedian(const cv::Mat& image, int tx, int ty, int tile, int stride) {
  std::array<int, 64> samples{};  // tile_px <= 256 and stride >= tile/8 is not assumed:
  int n = 0;                      // keep at most 64 evenly spread samples
  ForEachTileSample<T>(image, tx, ty, tile, stride,
                       [&](int, int, T value) { samples[n++] = value; });
  if (n == 0) return image.ptr<T>(ty * tile)[tx * tile];
  std::nth_element(samples.begin(), samples.begin() + n / 2, samples.begin() + n);
  return samples[n / 2];
}

#if defined(ZENITH_SSE2)
// TileMedian of up to 16 whole 16 x 16 tiles of an 8-bit image with 4-pixel sample steps
// (the defaults): each tile's 16 samples (rows and columns 2, 6, 10, 14) are gathered
// into a register, the registers transposed so that each tile has a byte lane, and the
// lanes go through the median-of-16 network together.
void WholeTileMedians8(const cv::Mat& image, const TileAt* tiles, int count, float* median) {
  constexpr int kTile = 16;
  __m128i x[16];
  const __m128i low_byte = _mm_set1_epi32(0xFF);
  for (int lane = 0; lane < 16; ++lane) {
    if (lane >= count) {
      x[lane] = _mm_setzero_si128();
      continue;
    }
    const int tx = tiles[lane].tx, ty = tiles[lane].ty;
    __m128i rows[4];  // bytes 2, 6, 10 and 14 of the rows, in 32-bit lanes
    for (int j = 0; j < 4; ++j) {
      const std::uint8_t* row = image.ptr<std::uint8_t>(ty * kTile + 2 + 4 * j) + tx * kTile;
      rows[j] = _mm_and_si128(
          _mm_srli_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(row)), 16), low_byte);
    }
    x[lane] =
        _mm_packus_epi16(_mm_packs_epi32(rows[0], rows[1]), _mm_packs_epi32(rows[2], rows[3]));
  }
  // Four rounds of interleaving registers i and i + 8 transpose 16 x 16 bytes.
  for (int round = 0; round < 4; ++round) {
    __m128i y[16];
    for (int i = 0; i < 8; ++i) {
      y[2 * i] = _mm_unpacklo_epi8(x[i], x[i + 8]);
      y[2 * i + 1] = _mm_unpackhi_epi8(x[i], x[i + 8]);
    }
    for (int i = 0; i < 16; ++i) x[i] = y[i];
  }
  ApplyMedianNetworkToBytes<16>(x);
  alignas(16) std::uint8_t medians[16];
  _mm_store_si128(reinterpret_cast<__m128i*>(medians), x[kMedianNetwork<16>.median]);
  for (int lane = 0; lane < count; ++lane) median[tiles[lane].i] = medians[lane];
}
#endif

// The median of a tile's 3 x 3 neighbourhood of medians (fewer at the image's edge: the
// one with count / 2 smaller), through the median-of-9 network; missing neighbours are
// padded below and above so that the network's median is that one.
float NeighbourhoodMedian(const std::vector<float>& median, int tx, int ty, int tiles_x,
                          int tiles_y) {
  std::array<float, 9> w;
  int count = 0;
  for (int y = std::max(0, ty - 1); y <= std::min(tiles_y - 1, ty + 1); ++y) {
    for (int x = std::max(0, tx - 1); x <= std::min(tiles_x - 1, tx + 1); ++x)
      w[count++] = median[y * tiles_x + x];
  }
  const int below = 4 - count / 2;
  for (int i = count; i < 9; ++i)
    w[i] = i - count < below ? -std::numeric_limits<float>::infinity()
                             : std::numeric_limits<float>::infinity();
  ApplyMedianNetwork<9>([&w](int low, int high) {
    const float smaller = std::min(w[low], w[high]);
    w[high] = std::max(w[low], w[high]);
    w[low] = smaller;
  });
  return w[kMedianNetwork<9>.median];
}

// The tiles whose flags are set, row by row, eight flags a step over the (mostly zero)
// array; each with its column and row, so that no loop over them divides by tiles_x.
void FlaggedTiles(const std::vector<std::uint8_t>& flags, int tiles_x, int tiles_y,
                  std::vector<TileAt>& tiles) {
  tiles.clear();
  for (int ty = 0; ty < tiles_y; ++ty) {
    const std::uint8_t* row = flags.data() + ty * tiles_x;
    for (int tx = 0; tx < tiles_x; tx += 8) {
      std::uint64_t word = 0;
      std::memcpy(&word, row + tx, std::min(8, tiles_x - tx));
      for (; word != 0; word &= word - 1) {
        // Flags are 0 or 1: a set bit is a flag's lowest.
        const int x = tx + __builtin_ctzll(word) / 8;
        tiles.push_back({ty * tiles_x + x, x, ty});
      }
    }
  }
}

// The plane through the medians of a tile and its neighbours (3 x 3, fewer at the image's
// edge), by least squares: its gradient in DN per pixel, and the medians' RMS distance from
// it (a glow's flank is a plane; a lamp or a sunlight patch's edge is not). The RMS is
// measured only where the plane climbs at least `min_climb_dn` from the tile's centre to
// its edge (otherwise it is left infinite: no slope to follow).
struct BackgroundPlane {
  Eigen::Vector2d gradient = Eigen::Vector2d::Zero();
  double rms_dn = std::numeric_limits<double>::infinity();
};
BackgroundPlane FitBackgroundPlane(const std::vector<float>& tile_median, int tx, int ty,
                                   int tiles_x, int tiles_y, int tile, double min_climb_dn) {
  const int x0 = std::max(0, tx - 1), x1 = std::min(tiles_x - 1, tx + 1);
  const int y0 = std::max(0, ty - 1), y1 = std::min(tiles_y - 1, ty + 1);
  const int count = (x1 - x0 + 1) * (y1 - y0 + 1);
  BackgroundPlane plane;
  if (count < 4) return plane;
  Eigen::Vector3d c;  // value at the tile, steps per tile along x and y
  if (count == 9) {
    // The full neighbourhood's normal equations are diagonal, diag(9, 6, 6): the steps are
    // the differences of the outer columns' and rows' sums over 6.
    const float* r0 = &tile_median[(ty - 1) * tiles_x + tx - 1];
    const float* r1 = r0 + tiles_x;
    const float* r2 = r1 + tiles_x;
    const double sum = (r0[0] + r0[1] + r0[2]) + (r1[0] + r1[1] + r1[2]) + (r2[0] + r2[1] + r2[2]);
    c = Eigen::Vector3d(sum / 9.0, ((r0[2] + r1[2] + r2[2]) - (r0[0] + r1[0] + r2[0])) / 6.0,
                        ((r2[0] + r2[1] + r2[2]) - (r0[0] + r0[1] + r0[2])) / 6.0);
  } else {
    Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector3d row(1.0, x - tx, y - ty);
        normal += row * row.transpose();
        rhs += row * tile_median[y * tiles_x + x];
      }
    }
    c = normal.ldlt().solve(rhs);
  }
  plane.gradient = c.tail<2>() / tile;
  if (0.5 * (std::abs(c(1)) + std::abs(c(2))) < min_climb_dn) return plane;
  double sum_sq = 0.0;
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const double r = tile_median[y * tiles_x + x] - (c(0) + c(1) * (x - tx) + c(2) * (y - ty));
      sum_sq += r * r;
    }
  }
  plane.rms_dn = std::sqrt(sum_sq / count);
  return plane;
}

// How many of a tile's samples (TileMedian's) lie farther than `tolerance_dn` from the
// plane of this gradient through them (its offset their median): a glow's flank has
// none but a dot's or a speck's, texture or an edge inside the tile many.
template <typename T>
int SamplesOffPlane(const cv::Mat& image, int tx, int ty, int tile, int stride,
                    const Eigen::Vector2d& gradient, double tolerance_dn) {
  std::array<double, 64> residual{};
  int n = 0;
  ForEachTileSample<T>(image, tx, ty, tile, stride, [&](int u, int v, T value) {
    residual[n++] = value - (gradient.x() * u + gradient.y() * v);
  });
  if (n == 0) return 0;
  std::array<double, 64> sorted = residual;
  std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.begin() + n);
  const double offset = sorted[n / 2];
  int off = 0;
  for (int k = 0; k < n; ++k) off += std::abs(residual[k] - offset) > tolerance_dn;
  return off;
}

// How far a tile's background climbs from its centre to its edge on a slope: per axis,
// the smaller of the steps to the two neighbouring tiles where both climb the same way
// (one bright neighbour, a lamp, is not a slope), half of it to the edge; the two axes
// added, for the corner.
double HalfTileSlope(const std::vector<float>& tile_median, int tx, int ty, int tiles_x,
                     int tiles_y) {
  const auto at = [&](int x, int y) {
    return tile_median[std::clamp(y, 0, tiles_y - 1) * tiles_x + std::clamp(x, 0, tiles_x - 1)];
  };
  const auto climb = [](float before, float centre, float after) {
    const float a = centre - before, b = after - centre;
    return (a > 0) == (b > 0) ? std::min(std::abs(a), std::abs(b)) : 0.0f;
  };
  const float centre = at(tx, ty);
  return 0.5 * (climb(at(tx - 1, ty), centre, at(tx + 1, ty)) +
                climb(at(tx, ty - 1), centre, at(tx, ty + 1)));
}

template <typename T>
ThresholdResult Compute(const cv::Mat& image, const ThresholdOptions& options,
                        double known_noise_dn) {
  ThresholdResult result;
  const int tile = options.tile_px;
  result.tile_px = tile;
  result.tiles_x = std::max(1, (image.cols + tile - 1) / tile);
  result.tiles_y = std::max(1, (image.rows + tile - 1) / tile);
  const int n = result.tiles_x * result.tiles_y;
  const bool is16 = sizeof(T) == 2;

  // Global statistics from a sparse subsample: the background (median), the darkest
  // background (1st percentile) and the noise. The noise comes from the differences of
  // horizontally neighbouring pixels, which a smooth gradient (a glow, a window's light,
  // the illuminator's fall-off) leaves alone where the spread of the values would
  // measure the gradient: for Gaussian noise sigma, the median of |a - b| is
  // 0.6745 * sqrt(2) * sigma.
  const int shift = is16 ? 4 : 0;
  const int bins = is16 ? 4096 : 256;
  // Four interleaved histograms: a background repeats the same bin, and one histogram
  // would wait on its own last increment.
  std::vector<int> partial(4 * bins, 0), differences(bins, 0);
  long long total = 0;
  int max_sample = 0;
  // About 2000 samples whatever the resolution: plenty for a median and its spread.
  const int s =
      std::max(2 * options.sample_stride,
               static_cast<int>(std::sqrt(image.rows * static_cast<double>(image.cols) / 2048)));
  int* const p0 = partial.data();
  int* const p1 = p0 + bins;
  int* const p2 = p1 + bins;
  int* const p3 = p2 + bins;
  const auto difference = [&](const T* row, int u) {
    ++differences[std::abs(static_cast<int>(row[u + 1]) - static_cast<int>(row[u])) >> shift];
  };
  for (int v = s / 2; v < image.rows; v += s) {
    const T* row = image.ptr<T>(v);
    int u = s / 2;
    for (; u + 3 * s + 1 < image.cols; u += 4 * s) {
      const int a = row[u], b = row[u + s], c = row[u + 2 * s], d = row[u + 3 * s];
      ++p0[a >> shift];
      ++p1[b >> shift];
      ++p2[c >> shift];
      ++p3[d >> shift];
      difference(row, u);
      difference(row, u + 2 * s);
      max_sample = std::max(max_sample, std::max(std::max(a, b), std::max(c, d)));
      total += 4;
    }
    for (; u < image.cols; u += s) {
      ++p0[row[u] >> shift];
      if (u + 1 < image.cols) difference(row, u);
      max_sample = std::max<int>(max_sample, row[u]);
      ++total;
    }
  }
  std::vector<int> histogram(bins, 0);
  for (int k = 0; k < 4; ++k)
    for (int i = 0; i < bins; ++i) histogram[i] += partial[k * bins + i];
  if (total == 0 && !image.empty()) {
    ++histogram[image.ptr<T>(0)[0] >> shift];
    max_sample = image.ptr<T>(0)[0];
    total = 1;
  }
  const auto median_bin_of = [](const std::vector<int>& h) {
    long long count = 0;
    for (int x : h) count += x;
    long long cumulative = 0;
    int bin = 0;
    for (; bin < static_cast<int>(h.size()) - 1; ++bin) {
      cumulative += h[bin];
      if (2 * cumulative >= count) break;
    }
    return bin;
  };
  const double bin = is16 ? 16.0 : 1.0;
  result.background_dn = (median_bin_of(histogram) + (is16 ? 0.5 : 0.0)) * bin;
  // Quantisation makes the median difference of clean 8-bit noise 0 or 1 DN: at least
  // half a DN.
  result.noise_dn = known_noise_dn > 0.0 ? known_noise_dn
                                         : std::max(0.5, median_bin_of(differences) * bin) /
                                               (0.6745 * std::sqrt(2.0));
  result.full_scale_dn = !is16                ? 255.0
                         : max_sample <= 1023 ? 1023.0
                         : max_sample <= 4095 ? 4095.0
                                              : 65535.0;
  const double contrast = std::max(options.min_contrast_fraction * result.full_scale_dn,
                                   options.noise_k * result.noise_dn);
  const bool fixed = options.mode == ThresholdOptions::Mode::kFixed;
  // The floor: the contrast above the darkest background, the 1st percentile of the
  // subsample (a few dead pixels or dark specks do not lower it). No tile's level is
  // below it, and a tile without a pixel at it holds nothing bright.
  double dark_dn = 0.0;
  {
    long long cumulative = 0;
    int b = 0;
    for (; b < bins - 1; ++b) {
      cumulative += histogram[b];
      if (100 * cumulative >= total) break;
    }
    dark_dn = b * bin;
  }
  result.level_dn = std::clamp(fixed ? options.fixed_level_dn : std::ceil(dark_dn + contrast), 1.0,
                               result.full_scale_dn);

  result.tile_active.assign(n, 0);
  MarkActiveTiles<T>(image, static_cast<int>(result.level_dn), tile, result.tiles_x,
                     result.tile_active);
  result.tile_level_dn.assign(n, static_cast<int>(result.level_dn));
  result.tile_background_dn.assign(n, static_cast<float>(result.background_dn));
  if (fixed) return result;
  // Every active tile's background is the median of its 3 x 3 neighbourhood's tile
  // medians, so the medians of the active tiles and of their neighbours are needed.
  std::vector<TileAt> active, measure;
  active.reserve(n);
  measure.reserve(n);
  FlaggedTiles(result.tile_active, result.tiles_x, result.tiles_y, active);
  // The active flags dilated by one tile: along the row-major array, then across its rows
  // (flag loops the compiler vectorises). A row's first and last tiles also flag the tiles
  // at the other ends of the rows beside theirs: a few medians more, none missing.
  const std::uint8_t* flags = result.tile_active.data();
  const int tiles_x = result.tiles_x;
  std::vector<std::uint8_t> along(flags, flags + n), needed(n);
  for (int i = 1; i < n; ++i) along[i] |= flags[i - 1];
  for (int i = 0; i + 1 < n; ++i) along[i] |= flags[i + 1];
  std::copy(along.begin(), along.end(), needed.begin());
  for (int i = tiles_x; i < n; ++i) needed[i] |= along[i - tiles_x];
  for (int i = 0; i + tiles_x < n; ++i) needed[i] |= along[i + tiles_x];
  FlaggedTiles(needed, result.tiles_x, result.tiles_y, measure);
  std::vector<float> median(n, static_cast<float>(result.background_dn));
  // Whole tiles at the default size and steps sixteen at a time, the others one by one.
#if defined(ZENITH_SSE2)
  const bool batched = !is16 && tile == 16 && std::max(options.sample_stride, tile / 8) == 4;
#else
  const bool batched = false;
#endif
  const int whole_x = image.cols / tile, whole_y = image.rows / tile;
  std::array<TileAt, 16> batch;
  int batch_size = 0;
  for (const TileAt& t : measure) {
    if (!batched || t.tx >= whole_x || t.ty >= whole_y) {
      median[t.i] =
          static_cast<float>(TileMedian<T>(image, t.tx, t.ty, tile, options.sample_stride));
      continue;
    }
    batch[batch_size++] = t;
#if defined(ZENITH_SSE2)
    if (batch_size == 16) {
      WholeTileMedians8(image, batch.data(), batch_size, median.data());
      batch_size = 0;
    }
#endif
  }
#if defined(ZENITH_SSE2)
  if (batch_size > 0) WholeTileMedians8(image, batch.data(), batch_size, median.data());
#endif
  for (const auto& [i, tx, ty] : active) {
    const float background = NeighbourhoodMedian(median, tx, ty, result.tiles_x, result.tiles_y);
    const double tile_contrast =
        options.noise_grows_with_background
            ? std::max(contrast, options.noise_k * result.noise_dn *
                                     std::sqrt(background / std::max(1.0, result.background_dn)))
            : contrast;
    // On a slope (a plane through the 3 x 3 medians that fits them and the tile's own
    // samples, and climbs enough to matter: ThresholdOptions), the level and background
    // follow it across the tile. The plane passes through the tile's background, the
    // median of its samples, which lies 1.5-2.5 pixels up the slope from the centre: a
    // margin kept (without it OpenCV's fruits.jpg held a 6-dot landmark in its peel). A
    // lamp's tiles (level at full scale) stay flat: a lamp stays one blob.
    if (options.level_follows_background_slope &&
        background + tile_contrast < result.full_scale_dn) {
      const BackgroundPlane plane =
          FitBackgroundPlane(median, tx, ty, result.tiles_x, result.tiles_y, tile,
                             options.slope_min_climb_fraction * tile_contrast);
      if (plane.rms_dn <= options.slope_max_rms_fraction * tile_contrast &&
          SamplesOffPlane<T>(image, tx, ty, tile, options.sample_stride, plane.gradient,
                             0.5 * tile_contrast) <= options.slope_max_samples_off) {
        if (result.tile_slope_u_dn.empty()) {
          result.tile_slope_u_dn.assign(n, 0.0f);
          result.tile_slope_v_dn.assign(n, 0.0f);
        }
        result.tile_slope_u_dn[i] = static_cast<float>(plane.gradient.x());
        result.tile_slope_v_dn[i] = static_cast<float>(plane.gradient.y());
      }
    }
    result.tile_background_dn[i] = background;
    // Never below the floor; saturated pixels are always bright, so a lamp stays one
    // blob across tiles.
    const double slope_dn = options.level_covers_background_slope
                                ? HalfTileSlope(median, tx, ty, result.tiles_x, result.tiles_y)
                                : 0.0;
    result.tile_level_dn[i] = static_cast<int>(
        std::clamp(std::max(result.level_dn, std::ceil(background + tile_contrast + slope_dn)), 1.0,
                   result.full_scale_dn));
  }
  return result;
}

}  // namespace

ThresholdResult ComputeThreshold(const cv::Mat& image, const ThresholdOptions& options,
                                 double known_noise_dn) {
  if (image.depth() == CV_16U) return Compute<std::uint16_t>(image, options, known_noise_dn);
  return Compute<std::uint8_t>(image, options, known_noise_dn);
}

}  // namespace zenith::detect
