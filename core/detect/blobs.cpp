// Stage 2: bright runs per row, union-find over touching runs (8-connectivity), blob
// statistics, and one re-threshold pass inside blobs too large to be dots.
#include "zenith/detect/blobs.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numeric>

#include "simd.hpp"
#if defined(ZENITH_SSE2)
#include <emmintrin.h>
#elif defined(ZENITH_NEON)
#include <arm_neon.h>
#endif

#include "lanes.hpp"

namespace zenith::detect {

double Blob::SpreadRatio() const { return (var_u + var_v) * 2.0 * M_PI / std::max(1, area_px); }

double Blob::Elongation() const {
  const double mean = 0.5 * (var_u + var_v);
  const double d = std::sqrt(0.25 * (var_u - var_v) * (var_u - var_v) + cov_uv * cov_uv);
  const double major = mean + d, minor = std::max(mean - d, 1e-12);
  return std::sqrt(major / minor);
}

double Blob::EquivalentDiameterPx() const { return std::sqrt(4.0 * area_px / M_PI); }

bool BlobOptions::IsValid(std::string* why) const {
  auto fail = [why](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (split_min_area_px < 1) return fail("split_min_area_px must be >= 1");
  if (!(split_contrast_fraction > 0.0 && split_contrast_fraction < 1.0)) {
    return fail("split_contrast_fraction must be in (0, 1)");
  }
  if (max_runs < 1) return fail("max_runs must be >= 1");
  if (!(reseparate_min_elongation >= 1.0)) return fail("reseparate_min_elongation must be >= 1");
  if (reseparate_min_area_px < 1) return fail("reseparate_min_area_px must be >= 1");
  return true;
}

namespace {

struct Run {
  int v, u0, u1;  // row, first column, one past the last column
};

// The first column in [u, end) whose value is bright (>= level) when `want_bright`, dark
// (< level) otherwise; `end` when there is none. SIMD takes 16 (8-bit) or 8 (16-bit)
// pixels a step, reading ahead up to the row's `cols` pixels, past `end` (runs and dark
// stretches end anywhere inside a tile, and tiles are 16 pixels).
inline int FindEdge(const std::uint8_t* row, int u, int end, [[maybe_unused]] int cols, int level,
                    bool want_bright) {
#if defined(ZENITH_SSE2)
  const __m128i lv = _mm_set1_epi8(static_cast<char>(level)), zero = _mm_setzero_si128();
  for (; u < end && u + 16 <= cols; u += 16) {
    const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + u));
    // level -sat x is 0 exactly where x >= level.
    const unsigned bright =
        static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_subs_epu8(lv, x), zero)));
    const int n = std::min(16, end - u);
    const unsigned hits = (want_bright ? bright : ~bright) & ((1u << n) - 1);
    if (hits) return u + __builtin_ctz(hits);
  }
  u = std::min(u, end);
#elif defined(ZENITH_NEON) && defined(__aarch64__)
  const uint8x16_t lv = vdupq_n_u8(static_cast<std::uint8_t>(level));
  for (; u + 16 <= end; u += 16) {
    const uint8x16_t bright = vcgeq_u8(vld1q_u8(row + u), lv);
    if (want_bright ? vmaxvq_u8(bright) != 0 : vminvq_u8(bright) == 0) break;
  }
#endif
  while (u < end && (row[u] >= level) != want_bright) ++u;
  return u;
}

inline int FindEdge(const std::uint16_t* row, int u, int end, [[maybe_unused]] int cols, int level,
                    bool want_bright) {
#if defined(ZENITH_SSE2)
  const __m128i lv = _mm_set1_epi16(static_cast<short>(level)), zero = _mm_setzero_si128();
  for (; u < end && u + 8 <= cols; u += 8) {
    const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + u));
    // Two mask bits per 16-bit lane.
    const unsigned bright =
        static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi16(_mm_subs_epu16(lv, x), zero)));
    const int n = std::min(8, end - u);
    const unsigned hits = (want_bright ? bright : ~bright) & ((1u << (2 * n)) - 1);
    if (hits) return u + __builtin_ctz(hits) / 2;
  }
  u = std::min(u, end);
#elif defined(ZENITH_NEON) && defined(__aarch64__)
  const uint16x8_t lv = vdupq_n_u16(static_cast<std::uint16_t>(level));
  for (; u + 8 <= end; u += 8) {
    const uint16x8_t bright = vcgeq_u16(vld1q_u16(row + u), lv);
    if (want_bright ? vmaxvq_u16(bright) != 0 : vminvq_u16(bright) == 0) break;
  }
#endif
  while (u < end && (row[u] >= level) != want_bright) ++u;
  return u;
}

// The level and background of each tile of the current tile row, or constant ones (one
// tile as wide as any image).
class Levels {
 public:
  explicit Levels(const ThresholdResult& t)
      : t_(&t), tile_(t.tile_px), floor_(static_cast<int>(t.level_dn)) {
    if ((tile_ & (tile_ - 1)) == 0) shift_ = __builtin_ctz(static_cast<unsigned>(tile_));
  }
  Levels(int level, int background)
      : tile_(1 << 30), floor_(level), level_(level), background_(background) {}
  // Selects the tile row holding image row v.
  void Row(int v) {
    v_ = v;
    if (!t_ || (v >= row_begin_ && v < row_begin_ + tile_)) return;
    const int ty = TileOf(v);
    row_begin_ = ty * tile_;
    const int offset = ty * t_->tiles_x;
    row_offset_ = offset;
    levels_ = t_->tile_level_dn.data() + offset;
    backgrounds_ = t_->tile_background_dn.data() + offset;
  }
  // The tile column of column u (a shift for the usual power-of-two tiles; no division in
  // the per-pixel loops, which step from tile to tile).
  int TileOf(int u) const {
    if (!t_) return 0;
    return shift_ >= 0 ? u >> shift_ : u / tile_;
  }
  int TileBegin(int tx) const { return tx * tile_; }
  int Level(int tx) const { return t_ ? levels_[tx] : level_; }
  // No tile's level is below it: a pixel under it is dark anywhere.
  int Floor() const { return floor_; }
  // Backgrounds are medians of pixel values, so whole numbers.
  int Background(int tx) const { return t_ ? static_cast<int>(backgrounds_[tx]) : background_; }
  // A tile whose level and background are planes (ThresholdResult::Sloped): judged pixel by
  // pixel along the current row.
  bool Sloped(int tx) const { return t_ && t_->Sloped(row_offset_ + tx); }
  ThresholdResult::SlopedRow SlopedRow(int tx) const {
    return t_->SlopedRowOf(row_offset_ + tx, v_);
  }
  double LevelOnRow(const ThresholdResult::SlopedRow& row, int u) const {
    return t_->LevelOnRow(row, u);
  }
  int BackgroundOnRow(const ThresholdResult::SlopedRow& row, int u) const {
    return t_->BackgroundOnRow(row, u);
  }

 private:
  const ThresholdResult* t_ = nullptr;
  int tile_;
  int floor_;
  int shift_ = -1;
  int row_begin_ = -(1 << 30);
  int row_offset_ = 0, v_ = 0;
  int level_ = 0, background_ = 0;
  const int* levels_ = nullptr;
  const float* backgrounds_ = nullptr;
};

// Appends the bright runs of row v within [u_begin, u_end). False when max_runs is hit.
// Dark stretches are skipped at the floor level across tiles, and a pixel found there is
// judged at its tile's level; a run crossing tiles is extended at each tile's level.
template <typename T>
bool ScanSpan(const cv::Mat& image, int v, int u_begin, int u_end, Levels& levels, int max_runs,
              std::vector<Run>& runs) {
  levels.Row(v);
  const T* row = image.ptr<T>(v);
  const int floor = levels.Floor();
  int u = u_begin;
  while (u < u_end) {
    u = FindEdge(row, u, u_end, image.cols, floor, true);
    if (u >= u_end) break;
    int tx = levels.TileOf(u);
    int tile_end = std::min(u_end, levels.TileBegin(tx + 1));
    if (levels.Sloped(tx)) {
      const ThresholdResult::SlopedRow plane = levels.SlopedRow(tx);
      while (u < tile_end && row[u] < levels.LevelOnRow(plane, u)) ++u;
      if (u >= tile_end) continue;
    } else if (row[u] < levels.Level(tx)) {
      u = FindEdge(row, u + 1, tile_end, image.cols, levels.Level(tx), true);
      if (u >= tile_end) continue;
    }
    const int start = u;
    for (;;) {
      if (levels.Sloped(tx)) {
        const ThresholdResult::SlopedRow plane = levels.SlopedRow(tx);
        while (u < tile_end && row[u] >= levels.LevelOnRow(plane, u)) ++u;
      } else {
        u = FindEdge(row, u, tile_end, image.cols, levels.Level(tx), false);
      }
      if (u < tile_end || u >= u_end) break;
      ++tx;
      tile_end = std::min(u_end, levels.TileBegin(tx + 1));
    }
    if (static_cast<int>(runs.size()) >= max_runs) return false;
    runs.push_back({v, start, u});
  }
  return true;
}

#if defined(ZENITH_SSE2)
// 8-bit spans of one tile row whose tiles are all flat (not sloped) with levels of at most
// 255: each column's level in a row of bytes, filled once per tile row, so that a row is
// judged sixteen pixels a step against its columns' own levels, with no walk from tile to
// tile. The runs are those ScanSpan finds: maximal stretches of pixels at or above their
// tile's level (a run crossing tiles is extended at each tile's level).
class FlatSpans8 {
 public:
  // False (and nothing prepared) when a tile of [u_begin, u_end) is sloped or its level
  // exceeds 255: ScanSpan judges that span.
  bool Prepare(Levels& levels, int v, int u_begin, int u_end, int cols) {
    levels.Row(v);
    if (static_cast<int>(level_row_.size()) < cols + 16) level_row_.assign(cols + 16, 0);
    for (int tx = levels.TileOf(u_begin); levels.TileBegin(tx) < u_end; ++tx) {
      const int level = levels.Level(tx);
      if (levels.Sloped(tx) || level > 255) return false;
      const int a = std::max(u_begin, levels.TileBegin(tx)),
                b = std::min(u_end, levels.TileBegin(tx + 1));
      std::memset(level_row_.data() + a, std::max(0, level), b - a);
    }
    return true;
  }

  // Appends the bright runs of row v within the prepared [u_begin, u_end). False when
  // max_runs is hit.
  bool Scan(const std::uint8_t* row, int v, int u_begin, int u_end, int cols, int max_runs,
            std::vector<Run>& runs) const {
    const __m128i zero = _mm_setzero_si128();
    int start = -1;  // the open run's first column
    const auto close = [&](int end) {
      if (static_cast<int>(runs.size()) >= max_runs) return false;
      runs.push_back({v, start, end});
      start = -1;
      return true;
    };
    int u = u_begin;
    for (; u < u_end && u + 16 <= cols; u += 16) {
      const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + u));
      const __m128i level =
          _mm_loadu_si128(reinterpret_cast<const __m128i*>(level_row_.data() + u));
      // level -sat x is 0 exactly where x >= level.
      unsigned bright =
          static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_subs_epu8(level, x), zero)));
      const int n = std::min(16, u_end - u);
      const unsigned lanes = (1u << n) - 1;
      bright &= lanes;
      if (start < 0 && bright == 0) continue;
      if (start >= 0 && bright == lanes) continue;
      // Alternate: the next bright lane opens a run, the next dark one closes it.
      unsigned done = 0;  // lanes already walked
      while (done != lanes) {
        const unsigned wanted = (start < 0 ? bright : ~bright) & lanes & ~done;
        if (!wanted) break;
        const int k = __builtin_ctz(wanted);
        if (start < 0) {
          start = u + k;
        } else if (!close(u + k)) {
          return false;
        }
        done = (2u << k) - 1;
      }
    }
    for (; u < u_end; ++u) {  // the last pixels of a row narrower than a step
      const bool bright = row[u] >= level_row_[u];
      if (bright && start < 0) start = u;
      if (!bright && start >= 0 && !close(u)) return false;
    }
    return start < 0 || close(u_end);
  }

 private:
  std::vector<std::uint8_t> level_row_;
};
#endif

int Find(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

// Labels runs (sorted by row, then column) and returns, for each run, a dense blob label.
std::vector<int> LabelRuns(const std::vector<Run>& runs, int* blob_count) {
  const int n = static_cast<int>(runs.size());
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  int prev_begin = 0, prev_end = 0;  // runs of the previous row
  int i = 0;
  while (i < n) {
    const int v = runs[i].v;
    int row_end = i;
    while (row_end < n && runs[row_end].v == v) ++row_end;
    if (prev_end > prev_begin && runs[prev_begin].v == v - 1) {
      int p = prev_begin;
      for (int c = i; c < row_end; ++c) {
        // 8-connectivity: [a0, a1) and [b0, b1) touch when a0 <= b1 and b0 <= a1.
        while (p < prev_end && runs[p].u1 < runs[c].u0) ++p;
        for (int q = p; q < prev_end && runs[q].u0 <= runs[c].u1; ++q) {
          const int a = Find(parent, q), b = Find(parent, c);
          if (a != b) parent[std::max(a, b)] = std::min(a, b);
        }
      }
    }
    prev_begin = i;
    prev_end = row_end;
    i = row_end;
  }
  std::vector<int> label(n, -1), dense(n, -1);
  int count = 0;
  for (int r = 0; r < n; ++r) {
    const int root = Find(parent, r);
    if (dense[root] < 0) dense[root] = count++;
    label[r] = dense[root];
  }
  *blob_count = count;
  return label;
}

struct Moments {
  long long n = 0;
  // Weights are whole numbers (pixel minus a whole background): exact integer sums.
  long long w = 0, wu = 0, wv = 0;
  int max_dn = 0;
  // Sums of coordinates and their products over the pixels: exact in 64 bits.
  long long su = 0, sv = 0, suu = 0, svv = 0, suv = 0;
  int u_min = 1 << 30, u_max = -1, v_min = 1 << 30, v_max = -1;
};

// Sums of the values and of value * u over row[u, end), and their maximum, sixteen pixels
// a step, the last step masked; reads stay within the row's `cols` pixels. Returns the
// first column not done (`end`, unless the row's end is near).
inline int ValueSums8(const std::uint8_t* row, int u, int end, int cols, long long& sum,
                      long long& sum_u, int& max_dn) {
#if defined(ZENITH_SSE2)
  if (u >= end || u + 16 > cols) return u;
  const __m128i zero = _mm_setzero_si128();
  const __m128i index_lo = _mm_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7);
  const __m128i index_hi = _mm_setr_epi16(8, 9, 10, 11, 12, 13, 14, 15);
  // 64-bit sums of the values and of value * (step's first column); 32-bit sums of
  // value * (lane index), at most 2 * 255 * 15 a step.
  __m128i maximum = zero, values = zero, values_u = zero, values_i = zero;
  for (; u < end && u + 16 <= cols; u += 16) {
    const __m128i x = _mm_and_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(row + u)),
                                    FirstLanes(std::min(16, end - u)));
    maximum = _mm_max_epu8(maximum, x);
    const __m128i sad = _mm_sad_epu8(x, zero);  // two sums, in the low 16 bits of each half
    values = _mm_add_epi64(values, sad);
    values_u = _mm_add_epi64(values_u, _mm_mul_epu32(sad, _mm_set1_epi32(u)));
    values_i = _mm_add_epi32(values_i,
                             _mm_add_epi32(_mm_madd_epi16(_mm_unpacklo_epi8(x, zero), index_lo),
                                           _mm_madd_epi16(_mm_unpackhi_epi8(x, zero), index_hi)));
  }
  sum += SumOfHalves(values);
  sum_u += SumOfHalves(values_u) + SumOfQuarters(values_i);
  max_dn = std::max(max_dn, MaxByte(maximum));
  return std::min(u, end);
#else
  (void)row, (void)end, (void)cols, (void)sum, (void)sum_u, (void)max_dn;
  return u;
#endif
}

template <typename T>
std::vector<Blob> Measure(const cv::Mat& image, const std::vector<Run>& runs,
                          const std::vector<int>& label, int blob_count, Levels& levels) {
  std::vector<Moments> m(blob_count);
  for (std::size_t r = 0; r < runs.size(); ++r) {
    Moments& b = m[label[r]];
    const Run& run = runs[r];
    const T* row = image.ptr<T>(run.v);
    levels.Row(run.v);
    // Each pixel weighs value - background, at least 1. Where a tile's level is above its
    // background (the usual case), so are the run's pixels in it, and their weights are
    // value - background. Where the level is full scale, so are the pixels (inside a large
    // saturated lamp), and they weigh 1: value - (full scale - 1). With one of the two in
    // every tile the run crosses, the weights' sums are the run's value sums less its
    // per-tile (effective) background sums; otherwise each pixel is weighed on its own.
    constexpr int kFullScale = std::numeric_limits<T>::max();
    long long background_sum = 0, background_u_sum = 0;
    bool above_background = true;
    for (int u = run.u0, tx = levels.TileOf(run.u0); u < run.u1; ++tx) {
      int background = levels.Background(tx);
      const int end = std::min(run.u1, levels.TileBegin(tx + 1));
      if (levels.Sloped(tx)) {
        above_background = false;  // weighed pixel by pixel, on the background's plane
      } else if (levels.Level(tx) >= kFullScale) {
        background = kFullScale - 1;
      } else {
        above_background = above_background && levels.Level(tx) > background;
      }
      const long long len = end - u;
      background_sum += background * len;
      background_u_sum += background * ((u + end - 1) * len / 2);  // an even product
      u = end;
    }
    long long w_run = 0, wu_run = 0;
    int max_run = b.max_dn;
    if (above_background) {
      long long sum = 0, sum_u = 0;
      int u = run.u0;
      // Runs of a few pixels (a small dot's rows) cost less without the SIMD set-up and
      // reductions.
      constexpr int kShortRun = 8;
      if constexpr (sizeof(T) == 1) {
        if (run.u1 - run.u0 > kShortRun)
          u = ValueSums8(row, u, run.u1, image.cols, sum, sum_u, max_run);
      }
      for (; u < run.u1; ++u) {
        sum += row[u];
        sum_u += static_cast<long long>(row[u]) * u;
        max_run = std::max<int>(max_run, row[u]);
      }
      w_run = sum - background_sum;
      wu_run = sum_u - background_u_sum;
    } else {
      for (int u = run.u0, tx = levels.TileOf(run.u0); u < run.u1; ++tx) {
        const bool sloped = levels.Sloped(tx);
        const ThresholdResult::SlopedRow plane =
            sloped ? levels.SlopedRow(tx) : ThresholdResult::SlopedRow{};
        const int background = levels.Background(tx),
                  end = std::min(run.u1, levels.TileBegin(tx + 1));
        for (; u < end; ++u) {
          const int value = row[u];
          const int w =
              std::max(value - (sloped ? levels.BackgroundOnRow(plane, u) : background), 1);
          w_run += w;
          wu_run += static_cast<long long>(w) * u;
          max_run = std::max(max_run, value);
        }
      }
    }
    b.w += w_run;
    b.wu += wu_run;
    b.wv += w_run * run.v;
    b.max_dn = max_run;
    const long long len = run.u1 - run.u0;
    const long long first = run.u0, last = run.u1 - 1, v = run.v;
    const long long sum_u = (first + last) * len / 2;  // (first + last) * len is even
    // sum of u^2 for u in [first, last]: S(last) - S(first - 1), S(x) = x(x+1)(2x+1)/6.
    const long long sum_uu =
        (last * (last + 1) * (2 * last + 1) - (first - 1) * first * (2 * first - 1)) / 6;
    b.n += len;
    b.su += sum_u;
    b.sv += v * len;
    b.suu += sum_uu;
    b.svv += v * v * len;
    b.suv += v * sum_u;
    b.u_min = std::min(b.u_min, run.u0);
    b.u_max = std::max(b.u_max, run.u1 - 1);
    b.v_min = std::min(b.v_min, run.v);
    b.v_max = std::max(b.v_max, run.v);
  }
  std::vector<Blob> blobs(blob_count);
  for (int i = 0; i < blob_count; ++i) {
    const Moments& b = m[i];
    Blob& out = blobs[i];
    const double n = static_cast<double>(b.n);
    out.area_px = static_cast<int>(b.n);
    out.weight = static_cast<double>(b.w);
    out.centroid_px = {static_cast<double>(b.wu) / b.w, static_cast<double>(b.wv) / b.w};
    const double mu = static_cast<double>(b.su) / n, mv = static_cast<double>(b.sv) / n;
    // Continuous-pixel variance adds 1/12 per axis so a single pixel is a unit square.
    out.var_u = static_cast<double>(b.suu) / n - mu * mu + 1.0 / 12.0;
    out.var_v = static_cast<double>(b.svv) / n - mv * mv + 1.0 / 12.0;
    out.cov_uv = static_cast<double>(b.suv) / n - mu * mv;
    out.u_min = b.u_min;
    out.u_max = b.u_max;
    out.v_min = b.v_min;
    out.v_max = b.v_max;
    out.max_dn = b.max_dn;
  }
  return blobs;
}

// The smallest whole value m with ceil(m + contrast) > full_scale.
int FirstValueAboveFullScale(double contrast, double full_scale) {
  int m = std::max(0, static_cast<int>(std::floor(full_scale - contrast)));
  while (m > 0 && std::ceil(m - 1 + contrast) > full_scale) --m;
  while (!(std::ceil(m + contrast) > full_scale)) ++m;
  return m;
}

// How many of row[u0, u1) are below `limit`.
inline long long CountBelow(const std::uint8_t* row, int u0, int u1, int limit) {
  if (limit > 255) return u1 - u0;
  long long count = 0;
  int u = u0;
#if defined(ZENITH_SSE2)
  const __m128i lv = _mm_set1_epi8(static_cast<char>(limit)), zero = _mm_setzero_si128();
  const __m128i one = _mm_set1_epi8(1);
  for (; u + 16 <= u1; u += 16) {
    const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + u));
    // limit -sat x is non-zero exactly where x < limit; one per such lane, summed.
    const __m128i below = _mm_min_epu8(_mm_subs_epu8(lv, x), one);
    count += SumOfHalves(_mm_sad_epu8(below, zero));
  }
#endif
  for (; u < u1; ++u) count += row[u] < limit;
  return count;
}

inline long long CountBelow(const std::uint16_t* row, int u0, int u1, int limit) {
  long long count = 0;
  for (int u = u0; u < u1; ++u) count += row[u] < limit;
  return count;
}

template <typename T>
BlobResult Extract(const cv::Mat& image, const ThresholdResult& threshold,
                   const BlobOptions& options) {
  BlobResult result;
  const double full_scale_dn = threshold.full_scale_dn;
  Levels levels(threshold);
  std::vector<Run> runs;
  runs.reserve(1024);
  // Only active tiles hold pixels at or above the global level; inactive ones are skipped.
  std::vector<std::pair<int, int>> spans;  // column ranges of consecutive active tiles
  std::vector<char> flat_span;             // per span: judged by FlatSpans8
#if defined(ZENITH_SSE2)
  FlatSpans8 flat;
#endif
  const int tile = threshold.tile_px;
  for (int ty = 0; ty < threshold.tiles_y; ++ty) {
    spans.clear();
    const std::uint8_t* active = threshold.tile_active.data() + ty * threshold.tiles_x;
    for (int tx = 0; tx < threshold.tiles_x;) {
      std::uint64_t eight = 0;  // the next eight flags, mostly all zero
      if (tx + 8 <= threshold.tiles_x) std::memcpy(&eight, active + tx, sizeof eight);
      if (tx + 8 <= threshold.tiles_x && eight == 0) {
        tx += 8;
        continue;
      }
      if (!active[tx]) {
        ++tx;
        continue;
      }
      int end = tx;
      while (end < threshold.tiles_x && active[end]) ++end;
      spans.emplace_back(tx * tile, std::min(image.cols, end * tile));
      tx = end;
    }
    if (spans.empty()) continue;
    const int v_begin = ty * tile, v_end = std::min(image.rows, (ty + 1) * tile);
    flat_span.assign(spans.size(), 0);
#if defined(ZENITH_SSE2)
    if constexpr (sizeof(T) == 1) {
      for (std::size_t k = 0; k < spans.size(); ++k)
        flat_span[k] = flat.Prepare(levels, v_begin, spans[k].first, spans[k].second, image.cols);
    }
#endif
    for (int v = v_begin; v < v_end; ++v) {
      for (std::size_t k = 0; k < spans.size(); ++k) {
        const auto [u0, u1] = spans[k];
        bool complete = true;
#if defined(ZENITH_SSE2)
        if constexpr (sizeof(T) == 1) {
          if (flat_span[k]) {
            complete = flat.Scan(image.ptr<std::uint8_t>(v), v, u0, u1, image.cols,
                                 options.max_runs, runs);
          }
        }
#endif
        if (!flat_span[k]) complete = ScanSpan<T>(image, v, u0, u1, levels, options.max_runs, runs);
        if (!complete) {
          result.overflow = true;
          result.runs = static_cast<int>(runs.size());
          return result;
        }
      }
    }
  }
  result.runs = static_cast<int>(runs.size());
  int count = 0;
  const std::vector<int> label = LabelRuns(runs, &count);
  std::vector<Blob> blobs = Measure<T>(image, runs, label, count, levels);
  // Each blob's runs, contiguous in `blob_runs` from first_run[label] (a counting sort).
  std::vector<int> first_run(count + 1, 0), blob_runs(runs.size());
  for (int l : label) ++first_run[l + 1];
  for (int i = 0; i < count; ++i) first_run[i + 1] += first_run[i];
  {
    std::vector<int> next(first_run.begin(), first_run.end() - 1);
    for (int r = 0; r < static_cast<int>(runs.size()); ++r) blob_runs[next[label[r]]++] = r;
  }

  std::vector<int> values;           // scratch: the pixels of one large blob
  result.blobs.reserve(count + 16);  // and the parts of the few split

  // Runs of blob i thresholded again at `level` inside themselves: the blobs found.
  const auto rethreshold = [&](int i, int level, int background) {
    std::vector<Run> inner;
    inner.reserve(2 *
                  static_cast<std::size_t>(first_run[i + 1] - first_run[i]));  // a run or two each
    Levels inner_levels(level, background);
    for (int j = first_run[i]; j < first_run[i + 1]; ++j) {
      const int r = blob_runs[j];
      ScanSpan<T>(image, runs[r].v, runs[r].u0, runs[r].u1, inner_levels, options.max_runs, inner);
    }
    int inner_count = 0;
    const std::vector<int> inner_label = LabelRuns(inner, &inner_count);
    std::vector<Blob> found = Measure<T>(image, inner, inner_label, inner_count, inner_levels);
    for (Blob& b : found) b.split = true;
    return found;
  };

  for (int i = 0; i < count; ++i) {
    if (blobs[i].area_px < options.split_min_area_px) {
      if (blobs[i].area_px >= options.reseparate_min_area_px &&
          blobs[i].Elongation() > options.reseparate_min_elongation) {
        // Halfway from the level at the blob's centre to its maximum; where that leaves
        // one part (a dot touching a speck twice as bright), a quarter of the way.
        const int u = std::clamp(static_cast<int>(blobs[i].centroid_px.x()), 0, image.cols - 1),
                  v = std::clamp(static_cast<int>(blobs[i].centroid_px.y()), 0, image.rows - 1);
        const int level = threshold.TileLevel(u, v);
        bool separated = false;
        std::vector<Blob> parts;
        for (const double fraction : {0.5, 0.25}) {
          const int inner_level =
              static_cast<int>(std::ceil(level + fraction * (blobs[i].max_dn - level)));
          if (inner_level <= level) break;
          parts = rethreshold(i, inner_level, static_cast<int>(threshold.TileBackground(u, v)));
          if (parts.size() >= 2) {
            result.blobs.insert(result.blobs.end(), parts.begin(), parts.end());
            separated = true;
            break;
          }
        }
        if (separated) continue;
        // One disc-shaped part even a quarter of the way up, peaking at least the
        // contrast over the level: a dot grown into the bright side of its background (a
        // glow's flank, a sunlight patch's edge) where that passes the tile's level. The
        // dot stands for the blob. (Texture that barely clears the level keeps its shape.)
        const double contrast = level - threshold.TileBackground(u, v);
        if (parts.size() == 1 && parts[0].Elongation() <= options.reseparate_min_elongation &&
            parts[0].max_dn - level >= contrast) {
          result.blobs.push_back(parts[0]);
          continue;
        }
      }
      result.blobs.push_back(blobs[i]);
      continue;
    }
    // The inner level is the median of the blob's own pixels plus the contrast; a median
    // of `plateau` or more puts it above full scale, and nothing inside can be split off.
    // That is the case of a saturated lamp, and counting the pixels below `plateau`
    // decides it without the median.
    const double contrast = options.split_contrast_fraction * full_scale_dn;
    const int plateau = FirstValueAboveFullScale(contrast, full_scale_dn);
    const long long half = (blobs[i].area_px + 1) / 2;
    long long below_plateau = 0;
    for (int j = first_run[i]; j < first_run[i + 1] && below_plateau < half; ++j) {
      const Run& run = runs[blob_runs[j]];
      below_plateau += CountBelow(image.ptr<T>(run.v), run.u0, run.u1, plateau);
    }
    result.blobs.push_back(blobs[i]);  // kept whole too; the size filter drops it
    if (below_plateau < half) continue;
    // Median of the blob's own pixels: from a histogram for 8-bit images, by selection
    // for 16-bit ones (a 65536-bin histogram per blob would cost more than the pixels).
    int median = 0;
    if constexpr (sizeof(T) == 1) {
      // Four interleaved histograms: a saturated lamp repeats one bin, and a single
      // histogram would wait on its own last increment at every pixel.
      std::array<int, 4 * 256> partial{};
      for (int j = first_run[i]; j < first_run[i + 1]; ++j) {
        const int r = blob_runs[j];
        const T* row = image.ptr<T>(runs[r].v);
        int u = runs[r].u0;
        for (; u + 4 <= runs[r].u1; u += 4) {
          ++partial[row[u]];
          ++partial[256 + row[u + 1]];
          ++partial[512 + row[u + 2]];
          ++partial[768 + row[u + 3]];
        }
        for (; u < runs[r].u1; ++u) ++partial[row[u]];
      }
      long long cumulative = 0;
      const auto count = [&](int value) {
        return partial[value] + partial[256 + value] + partial[512 + value] + partial[768 + value];
      };
      while (median < 255 && (cumulative += count(median)) < half) ++median;
    } else {
      values.clear();
      for (int j = first_run[i]; j < first_run[i + 1]; ++j) {
        const int r = blob_runs[j];
        const T* row = image.ptr<T>(runs[r].v);
        values.insert(values.end(), row + runs[r].u0, row + runs[r].u1);
      }
      std::nth_element(values.begin(), values.begin() + (values.size() - 1) / 2, values.end());
      median = values[(values.size() - 1) / 2];
    }
    const int inner_level = static_cast<int>(std::ceil(median + contrast));
    if (inner_level > full_scale_dn) continue;  // a plateau: nothing inside
    for (const Blob& b : rethreshold(i, inner_level, median)) result.blobs.push_back(b);
  }
  return result;
}

}  // namespace

BlobResult ExtractBlobs(const cv::Mat& image, const ThresholdResult& threshold,
                        const BlobOptions& options) {
  if (image.empty()) return {};
  CV_Assert(image.channels() == 1 && (image.depth() == CV_8U || image.depth() == CV_16U));
  CV_Assert(threshold.tiles_x * threshold.tile_px >= image.cols &&
            threshold.tiles_y * threshold.tile_px >= image.rows);
  return image.depth() == CV_8U ? Extract<std::uint8_t>(image, threshold, options)
                                : Extract<std::uint16_t>(image, threshold, options);
}

}  // namespace zenith::detect
