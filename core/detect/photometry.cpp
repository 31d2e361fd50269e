// Photometry: ring medians, disc fluxes, re-centred centroids.
#include "photometry.hpp"

#include <algorithm>
#include <cstring>

#include "median_network.hpp"

namespace zenith::detect {

namespace {

// The median of at most kRingSamples values: the one with n / 2 smaller (ties broken by
// position). Branch-free counting beats std::nth_element threefold at this size.
int SmallMedian(const std::array<int, kRingSamples>& a, int n) {
  const int k = n / 2;
#if defined(ZENITH_SSE2)
  // Eight comparisons a step on 16-bit lanes (values shifted into the signed range);
  // padding lanes hold the largest value and sit after every real one, so they are
  // never counted below a real value. A true comparison is -1 in its lane: the lanes'
  // sum is minus the count.
  static_assert(kRingSamples == 24, "three vectors of eight");
  alignas(16) std::int16_t values[kRingSamples];
  for (int j = 0; j < kRingSamples; ++j)
    values[j] = static_cast<std::int16_t>(j < n ? a[j] - 32768 : 32767);
  const __m128i* v = reinterpret_cast<const __m128i*>(values);
  const __m128i v0 = _mm_load_si128(v), v1 = _mm_load_si128(v + 1), v2 = _mm_load_si128(v + 2);
  const __m128i i0 = _mm_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7);
  const __m128i i1 = _mm_setr_epi16(8, 9, 10, 11, 12, 13, 14, 15);
  const __m128i i2 = _mm_setr_epi16(16, 17, 18, 19, 20, 21, 22, 23);
  for (int i = 0; i < n; ++i) {
    const __m128i x = _mm_set1_epi16(values[i]), at = _mm_set1_epi16(static_cast<short>(i));
    const auto below_x = [&](__m128i vq, __m128i iq) {
      return _mm_or_si128(_mm_cmplt_epi16(vq, x),
                          _mm_and_si128(_mm_cmpeq_epi16(vq, x), _mm_cmplt_epi16(iq, at)));
    };
    __m128i sum = _mm_add_epi16(_mm_add_epi16(below_x(v0, i0), below_x(v1, i1)), below_x(v2, i2));
    sum = _mm_add_epi16(sum, _mm_srli_si128(sum, 8));
    sum = _mm_add_epi16(sum, _mm_srli_si128(sum, 4));
    sum = _mm_add_epi16(sum, _mm_srli_si128(sum, 2));
    if (-static_cast<std::int16_t>(_mm_cvtsi128_si32(sum)) == k) return a[i];
  }
  return a[0];
#else
  for (int i = 0; i < n; ++i) {
    int below = 0;
    for (int j = 0; j < n; ++j) below += (a[j] < a[i]) | ((a[j] == a[i]) & (j < i));
    if (below == k) return a[i];
  }
  return a[0];
#endif
}

// Median of the window's ring around the pixel (u0, v0); nullopt when all of it is
// outside the image.
template <typename T>
std::optional<int> RingBackground(const cv::Mat& image, int u0, int v0, const Window& window) {
  std::array<int, kRingSamples> ring{};
  int n = 0;
  if (u0 >= window.reach && v0 >= window.reach && u0 + window.reach < image.cols &&
      v0 + window.reach < image.rows) {
    const T* centre = image.ptr<T>(v0) + u0;
    const std::ptrdiff_t step = static_cast<std::ptrdiff_t>(image.step1());
    for (const auto& [du, dv] : window.ring) ring[n++] = centre[dv * step + du];
  } else {
    for (const auto& [du, dv] : window.ring) {
      const int u = u0 + du, v = v0 + dv;
      if (u >= 0 && v >= 0 && u < image.cols && v < image.rows) ring[n++] = image.ptr<T>(v)[u];
    }
  }
  if (n == 0) return std::nullopt;
  return SmallMedian(ring, n);
}

// Ring medians of `count` centres: background[i] for the ring of windows[i] around
// (u[i], v[i]), nullopt when the ring is wholly outside the image. In 8-bit images the
// rings inside the image go sixteen at a time through the median network, a byte lane
// per ring; the others (and 16-bit images) through RingBackground.
template <typename T>
void RingBackgrounds(const cv::Mat& image, const int* u, const int* v, const Window* const* windows,
                     int count, std::optional<int>* background) {
  int lane_of[16];
  for (int first = 0; first < count; first += 16) {
    const int end = std::min(count, first + 16);
    int lanes = 0;
    for (int i = first; i < end; ++i) {
      const Window& w = *windows[i];
      const bool inside = u[i] >= w.reach && v[i] >= w.reach && u[i] + w.reach < image.cols &&
                          v[i] + w.reach < image.rows;
      if (sizeof(T) == 1 && inside) {
        lane_of[lanes++] = i;
      } else {
        background[i] = RingBackground<T>(image, u[i], v[i], w);
      }
    }
#if defined(ZENITH_SSE2)
    if constexpr (sizeof(T) == 1) {
      if (lanes == 0) continue;
      alignas(16) std::uint8_t samples[kRingSamples][16] = {};
      const std::ptrdiff_t step = static_cast<std::ptrdiff_t>(image.step);
      // The ring's offsets in the image, once per window (a batch mostly shares one).
      std::array<std::ptrdiff_t, kRingSamples> offsets{};
      const Window* offsets_of = nullptr;
      const auto centre = [&](int lane) {
        return image.ptr<std::uint8_t>(v[lane_of[lane]]) + u[lane_of[lane]];
      };
      bool one_window = true;
      for (int lane = 1; lane < lanes; ++lane)
        one_window = one_window && windows[lane_of[lane]] == windows[lane_of[0]];
      if (one_window) {
        // Four lanes a 32-bit store (lanes past the last repeat it; their medians are
        // not read).
        for (int k = 0; k < kRingSamples; ++k)
          offsets[k] = windows[lane_of[0]]->ring[k].dv * step + windows[lane_of[0]]->ring[k].du;
        for (int lane = 0; lane < lanes; lane += 4) {
          const std::uint8_t* c0 = centre(lane);
          const std::uint8_t* c1 = lane + 1 < lanes ? centre(lane + 1) : c0;
          const std::uint8_t* c2 = lane + 2 < lanes ? centre(lane + 2) : c0;
          const std::uint8_t* c3 = lane + 3 < lanes ? centre(lane + 3) : c0;
          for (int k = 0; k < kRingSamples; ++k) {
            const std::ptrdiff_t o = offsets[k];
            const std::uint32_t word =
                c0[o] | c1[o] << 8 | c2[o] << 16 | static_cast<std::uint32_t>(c3[o]) << 24;
            std::memcpy(&samples[k][lane], &word, sizeof word);
          }
        }
      } else {
        for (int lane = 0; lane < lanes; ++lane) {
          const int i = lane_of[lane];
          if (windows[i] != offsets_of) {
            offsets_of = windows[i];
            for (int k = 0; k < kRingSamples; ++k)
              offsets[k] = offsets_of->ring[k].dv * step + offsets_of->ring[k].du;
          }
          for (int k = 0; k < kRingSamples; ++k) samples[k][lane] = centre(lane)[offsets[k]];
        }
      }
      __m128i r[kRingSamples];
      for (int k = 0; k < kRingSamples; ++k)
        r[k] = _mm_load_si128(reinterpret_cast<const __m128i*>(samples[k]));
      ApplyMedianNetworkToBytes<kRingSamples>(r);
      alignas(16) std::uint8_t medians[16];
      _mm_store_si128(reinterpret_cast<__m128i*>(medians), r[kMedianNetwork<kRingSamples>.median]);
      for (int lane = 0; lane < lanes; ++lane) background[lane_of[lane]] = medians[lane];
    }
#else
    for (int lane = 0; lane < lanes; ++lane)
      background[lane_of[lane]] =
          RingBackground<T>(image, u[lane_of[lane]], v[lane_of[lane]], *windows[lane_of[lane]]);
#endif
  }
}

// Re-centring stops after a step shorter than this. Each step is about 2 % of the one
// before (measured on the benchmark frame: 0.030 px on average from the blob's centroid,
// then 0.0006 px), so the step after one of 0.05 px would move the centroid by about
// 0.001 px, a thirtieth of a dot's noise (0.031 px).
constexpr double kConvergedStepPx = 0.05;

// Background-subtracted centroid and flux in a disc window, re-centred each iteration
// when `recentre`. The background is the median of 24 samples on a ring just outside the
// window, which tolerates a neighbouring dot entering part of the ring. The centroid
// weighs pixels by their positive excess only. Pixel values and the median are whole
// numbers, so the sums are exact integers.
// `start_background` is the ring median at the pixel nearest to `c` (RingBackgrounds).
template <typename T>
Spot MeasureSpot(const cv::Mat& image, Eigen::Vector2d c, const Window& window, int iterations,
                 bool recentre, std::optional<int> start_background) {
  Spot spot{c, 0.0};
  const double radius = window.radius, r2 = radius * radius;
  // The ring follows the centre's nearest pixel; where that has not changed, neither
  // has the background.
  if (!start_background) return spot;
  int ring_u = RoundToInt(c.x()), ring_v = RoundToInt(c.y()), background = *start_background;
  for (int it = 0; it < iterations; ++it) {
    const int u_near = RoundToInt(c.x()), v_near = RoundToInt(c.y());
    if (u_near != ring_u || v_near != ring_v) {
      const auto background_or = RingBackground<T>(image, u_near, v_near, window);
      if (!background_or) return spot;
      background = *background_or;
      ring_u = u_near;
      ring_v = v_near;
    }
    const int v0 = std::max(0, CeilToInt(c.y() - radius));
    const int v1 = std::min(image.rows - 1, FloorToInt(c.y() + radius));
    long long w = 0, wu = 0, wv = 0, signed_flux = 0;
#if defined(ZENITH_SSE2)
    std::optional<ExcessSums> sums;
    const int u_first = std::max(0, CeilToInt(c.x() - radius));
    if constexpr (sizeof(T) == 1) sums.emplace(background, u_first);
    // A window of at most 16 rows, less than 16 pixels across, with the 16 bytes from its
    // left edge in the image: one masked load a row.
    const bool one_load_a_row = sizeof(T) == 1 && v1 - v0 < 16 && u_first + 16 <= image.cols &&
                                FloorToInt(c.x() + radius) < u_first + 16;
#else
    constexpr bool one_load_a_row = false;
#endif
    // The pixels [u0, u1] of a row whose chord of the disc is 2 half wide.
    const auto row_span = [&](double half) {
      return std::pair(std::max(0, CeilToInt(c.x() - half)),
                       std::min(image.cols - 1, FloorToInt(c.x() + half)));
    };
#if defined(ZENITH_SSE2)
    if (one_load_a_row) {
      // The rows' half-widths two at a time, then one masked load a row.
      alignas(16) double half[16];
      const __m128d cy = _mm_set1_pd(c.y()), r2s = _mm_set1_pd(r2);
      for (int j = 0; v0 + j <= v1; j += 2) {
        const __m128d dv = _mm_sub_pd(_mm_set_pd(v0 + j + 1, v0 + j), cy);
        _mm_store_pd(half + j, _mm_sqrt_pd(_mm_max_pd(_mm_setzero_pd(),
                                                      _mm_sub_pd(r2s, _mm_mul_pd(dv, dv)))));
      }
      const std::uint8_t* row = image.ptr<std::uint8_t>(v0);
      for (int v = v0; v <= v1; ++v, row += image.step) {
        const auto [u0, u1] = row_span(half[v - v0]);
        sums->AddSpan(row, u0, u1 + 1, v);
      }
    }
#endif
    for (int v = v0; v <= v1 && !one_load_a_row; ++v) {
      const double dv = v - c.y();
      const auto [u0, u1] = row_span(std::sqrt(std::max(0.0, r2 - dv * dv)));
      const T* row = image.ptr<T>(v);
      int u = u0;
#if defined(ZENITH_SSE2)
      if constexpr (sizeof(T) == 1) u = sums->AddRow(row, u, u1 + 1, image.cols, v);
#endif
      long long w_row = 0, wu_row = 0;
      for (; u <= u1; ++u) {  // the pixels SIMD did not take
        const int excess = row[u] - background;
        signed_flux += excess;
        const int weight = std::max(0, excess);
        w_row += weight;
        wu_row += static_cast<long long>(weight) * u;
      }
      w += w_row;
      wu += wu_row;
      wv += w_row * v;
    }
#if defined(ZENITH_SSE2)
    if (sums) {
      signed_flux += sums->values() - sums->count() * background;
      w += sums->w();
      wu += sums->wu();
      wv += sums->wv();
    }
#endif
    spot.flux = static_cast<double>(signed_flux);
    if (w <= 0 || !recentre) return spot;
    const Eigen::Vector2d next(static_cast<double>(wu) / w, static_cast<double>(wv) / w);
    const bool converged = (next - c).squaredNorm() < kConvergedStepPx * kConvergedStepPx;
    // A window that wanders more than its radius has lost its dot.
    if ((next - spot.center_px).norm() > radius) return spot;
    c = next;
    spot.center_px = c;
    if (converged) break;
  }
  return spot;
}

}  // namespace

Spot Measure(const cv::Mat& image, const Eigen::Vector2d& c, const Window& window, int iterations,
             bool recentre, std::optional<int> start_background) {
  return image.depth() == CV_8U
             ? MeasureSpot<std::uint8_t>(image, c, window, iterations, recentre, start_background)
             : MeasureSpot<std::uint16_t>(image, c, window, iterations, recentre, start_background);
}

void RingBackgrounds(const cv::Mat& image, const int* u, const int* v, const Window* const* windows,
                     int count, std::optional<int>* background) {
  if (image.depth() == CV_8U) {
    RingBackgrounds<std::uint8_t>(image, u, v, windows, count, background);
  } else {
    RingBackgrounds<std::uint16_t>(image, u, v, windows, count, background);
  }
}

namespace {

// Adds row[u, end) to `sum` sixteen bytes a step, the last step masked; reads stay
// within the row's `cols` bytes. Returns the first column not added.
inline int SumBytes(const std::uint8_t* row, int u, int end, int cols, int& sum) {
#if defined(ZENITH_SSE2)
  const __m128i zero = _mm_setzero_si128();
  __m128i total = zero;
  for (; u < end && u + 16 <= cols; u += 16) {
    const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + u));
    total = _mm_add_epi64(total,
                          _mm_sad_epu8(_mm_and_si128(x, FirstLanes(std::min(16, end - u))), zero));
  }
  sum += static_cast<int>(SumOfHalves(total));
  return std::min(u, end);
#else
  (void)row, (void)end, (void)cols, (void)sum;
  return u;
#endif
}

// Sum of (value - background) over the window's disc around the pixel (u0, v0); pixels
// outside the image are skipped.
template <typename T>
double DiscFlux(const cv::Mat& image, int u0, int v0, const DiscWindow& window, int background) {
  const int r = FloorToInt(window.radius);
#if defined(ZENITH_SSE2)
  // A masked disc wholly inside the image, with 16 readable bytes from its left edge: one
  // masked load a row.
  if (sizeof(T) == 1 && window.Masked() && u0 >= r && v0 >= r && v0 + r < image.rows &&
      u0 - r + 16 <= image.cols) {
    const std::ptrdiff_t step = static_cast<std::ptrdiff_t>(image.step);
    const std::uint8_t* left = image.ptr<std::uint8_t>(v0 - r) + (u0 - r);
    const __m128i zero = _mm_setzero_si128();
    __m128i total = zero;
    for (int dv = -r; dv <= r; ++dv, left += step) {
      const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(left));
      total = _mm_add_epi64(total, _mm_sad_epu8(_mm_and_si128(x, window.RowMask(dv)), zero));
    }
    return static_cast<double>(SumOfHalves(total)) -
           static_cast<double>(window.PixelCount()) * background;
  }
#endif
  long long sum = 0;
  int count = 0;
  for (int dv = -r; dv <= r; ++dv) {
    const int v = v0 + dv;
    if (v < 0 || v >= image.rows) continue;
    const int half = window.HalfWidth(dv);
    const int u_begin = std::max(0, u0 - half), u_end = std::min(image.cols - 1, u0 + half);
    const T* row = image.ptr<T>(v);
    int row_sum = 0;
    int u = u_begin;
    if constexpr (sizeof(T) == 1) u = SumBytes(row, u, u_end + 1, image.cols, row_sum);
    for (; u <= u_end; ++u) row_sum += row[u];
    sum += row_sum;
    count += std::max(0, u_end - u_begin + 1);
  }
  return static_cast<double>(sum) - static_cast<double>(count) * background;
}

}  // namespace

double DiscFlux(const cv::Mat& image, int u0, int v0, const DiscWindow& window, int background) {
  return image.depth() == CV_8U ? DiscFlux<std::uint8_t>(image, u0, v0, window, background)
                                : DiscFlux<std::uint16_t>(image, u0, v0, window, background);
}

}  // namespace zenith::detect
