// Photometry of the detector's later stages: disc windows with a ring of background
// samples just outside them, ring medians (sixteen rings at a time through a median
// network in 8-bit images), background-subtracted disc fluxes and re-centred centroids.
// Private to core/detect: the cell check, the light between cells and the centroid
// refinement measure through it.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <stdexcept>

#include "simd.hpp"
#if defined(ZENITH_SSE2)
#include <emmintrin.h>
#endif

#include "lanes.hpp"

namespace zenith::detect {

struct Spot {
  Eigen::Vector2d center_px;
  double flux = 0.0;  // sum of (value - background) in the window, signed: unbiased in noise
};

// Nearest integer, halves away from zero (std::lround without the library call, and
// without a branch: signs of ring offsets alternate).
inline int RoundToInt(double x) { return static_cast<int>(x + std::copysign(0.5, x)); }
// std::floor and std::ceil to int, inline (the build targets x86-64 without SSE4.1's
// rounding instructions).
inline int FloorToInt(double x) {
  const int i = static_cast<int>(x);
  return i - (x < i);
}
inline int CeilToInt(double x) {
  const int i = static_cast<int>(x);
  return i + (x > i);
}

// A disc of the given radius and 24 background samples on two circles just outside it.
// Built on the stack where it is needed: no allocation.
constexpr int kRingSamples = 24;
// The 24 unit directions (cos, sin) of the ring samples, every 15 degrees.
inline const std::array<std::array<double, 2>, kRingSamples>& RingDirections() {
  alignas(16) static const std::array<std::array<double, 2>, kRingSamples> directions = [] {
    std::array<std::array<double, 2>, kRingSamples> d{};
    for (int k = 0; k < kRingSamples; ++k)
      d[k] = {std::cos(k * M_PI / 12), std::sin(k * M_PI / 12)};
    return d;
  }();
  return directions;
}

struct Window {
  struct Offset {
    int du, dv;
  };
  double radius;
  std::array<Offset, kRingSamples> ring;  // filled by the constructor
  int reach = 0;                          // the largest |offset| of the ring, for the in-image test

  explicit Window(double r) : radius(r) {
    const auto& directions = RingDirections();
#if defined(ZENITH_SSE2)
    const __m128d sign = _mm_set1_pd(-0.0), half = _mm_set1_pd(0.5);
    __m128d farthest = _mm_setzero_pd();  // of |offset| before truncation, which keeps order
#endif
    for (int k = 0; k < kRingSamples; ++k) {
      const double rk = r + (k % 2 ? 1.5 : 0.75);
#if defined(ZENITH_SSE2)
      // Both coordinates at once, rounded as RoundToInt: truncation after adding 0.5
      // with the value's sign.
      const __m128d p = _mm_mul_pd(_mm_set1_pd(rk), _mm_load_pd(directions[k].data()));
      const __m128d rounded = _mm_add_pd(p, _mm_or_pd(_mm_and_pd(p, sign), half));
      farthest = _mm_max_pd(farthest, _mm_andnot_pd(sign, rounded));
      const __m128i du_dv = _mm_cvttpd_epi32(rounded);
      ring[k] = {_mm_cvtsi128_si32(du_dv), _mm_cvtsi128_si32(_mm_srli_si128(du_dv, 4))};
#else
      ring[k] = {RoundToInt(rk * directions[k][0]), RoundToInt(rk * directions[k][1])};
      reach = std::max({reach, std::abs(ring[k].du), std::abs(ring[k].dv)});
#endif
    }
#if defined(ZENITH_SSE2)
    reach = _mm_cvttsd_si32(_mm_max_sd(farthest, _mm_unpackhi_pd(farthest, farthest)));
#endif
  }
};

// A window whose disc is summed over integer offsets from its centre pixel, row by row:
// the rows' half-widths come from a table for the usual radii. A disc less than 16 pixels
// across also has, for each row, the mask of its pixels in the 16 bytes from its left
// edge, and its pixel count.
class DiscWindow : public Window {
 public:
  explicit DiscWindow(double r) : Window(r) {
    const int rows = std::min(kTableRows, FloorToInt(r) + 1);
    for (int dv = 0; dv < rows; ++dv) half_width_[dv] = ComputeHalfWidth(dv);
#if defined(ZENITH_SSE2)
    const int reach = FloorToInt(r);
    if (reach < kMaskedReach) {
      for (int dv = 0; dv <= reach; ++dv) {
        const int half = half_width_[dv];
        // Lanes reach - half .. reach + half.
        row_mask_[dv] = _mm_andnot_si128(FirstLanes(reach - half), FirstLanes(reach + half + 1));
        pixel_count_ += (dv ? 2 : 1) * (2 * half + 1);
      }
    }
#endif
  }
  // The largest |du| with du^2 + dv^2 <= radius^2, for |dv| <= radius.
  int HalfWidth(int dv) const {
    dv = std::abs(dv);
    return dv < kTableRows ? half_width_[dv] : ComputeHalfWidth(dv);
  }
#if defined(ZENITH_SSE2)
  // Discs reaching fewer than this many pixels from their centre are masked.
  static constexpr int kMaskedReach = 8;
  bool Masked() const { return pixel_count_ > 0; }
  // Row dv's pixels in the 16 bytes from column -reach, for |dv| <= reach (Masked()).
  __m128i RowMask(int dv) const { return row_mask_[std::abs(dv)]; }
  int PixelCount() const { return pixel_count_; }
#endif

 private:
  static constexpr int kTableRows = 64;
  std::array<int, kTableRows> half_width_;  // rows 0 .. radius, set by the constructor
#if defined(ZENITH_SSE2)
  __m128i row_mask_[kMaskedReach];  // rows 0 .. reach when Masked(), set by the constructor
  int pixel_count_ = 0;
#endif

  int ComputeHalfWidth(int dv) const {
    const double r2 = radius * radius, dv2 = static_cast<double>(dv) * dv;
    int w = static_cast<int>(std::sqrt(std::max(0.0, r2 - dv2)));
    while (static_cast<double>(w + 1) * (w + 1) + dv2 <= r2) ++w;
    while (w > 0 && static_cast<double>(w) * w + dv2 > r2) --w;
    return w;
  }
};

// A landmark's refinement windows, built when first asked for, in place (no allocation):
// one radius for its dots, and the cap for cells lit without a blob.
class WindowCache {
 public:
  const Window& Get(double radius) {
    for (int i = 0; i < size_; ++i)
      if (windows_[i]->radius == radius) return *windows_[i];
    if (size_ == kCapacity) throw std::logic_error("WindowCache: more than two radii");
    return windows_[size_++].emplace(radius);
  }

 private:
  static constexpr int kCapacity = 2;
  std::array<std::optional<Window>, kCapacity> windows_;
  int size_ = 0;
};

// Ring medians of `count` centres: background[i] for the ring of windows[i] around
// (u[i], v[i]), nullopt when the ring is wholly outside the image. In 8-bit images the
// rings inside the image go sixteen at a time through the median network, a byte lane
// per ring; the others (and 16-bit images) one by one.
void RingBackgrounds(const cv::Mat& image, const int* u, const int* v, const Window* const* windows,
                     int count, std::optional<int>* background);

// Background-subtracted centroid and flux in the window around c, re-centred each
// iteration when `recentre`; `start_background` is the ring median at the pixel nearest
// to c (from RingBackgrounds): nullopt, a ring wholly outside the image, leaves c as it is.
Spot Measure(const cv::Mat& image, const Eigen::Vector2d& c, const Window& window, int iterations,
             bool recentre, std::optional<int> start_background);

// Sum of (value - background) over the window's disc around the pixel (u0, v0); pixels
// outside the image are skipped.
double DiscFlux(const cv::Mat& image, int u0, int v0, const DiscWindow& window, int background);

// Background-subtracted fluxes of `count` discs at the pixels nearest to `centres`, all
// with one window: flux[i] = 0 where the ring is wholly outside the image. Fluxes are
// measured in order, up to and including the first for which `stop(i, flux)` is true;
// returns how many were measured. A disc whose plain sum of pixels is below `floor` takes
// no ring median: its flux (that sum less a background that is never negative) is below
// `floor` too, and flux[i] is the sum, for callers that only compare it with `floor` or
// more (a dark place costs a disc's sum instead of 24 scattered samples and a median).
// A floor of -infinity measures every flux exactly.
template <typename Stop>
int DiscFluxes(const cv::Mat& image, const Eigen::Vector2d* centres, int count,
               const DiscWindow& window, double floor, double* flux, Stop stop) {
  std::array<int, 16> u{}, v{}, ring_u{}, ring_v{}, ring_of{};
  std::array<double, 16> sum{};
  std::array<const Window*, 16> windows{};
  std::array<std::optional<int>, 16> background;
  int rings = 0;
  for (int i = 0; i < count; ++i) {
    u[i] = RoundToInt(centres[i].x());
    v[i] = RoundToInt(centres[i].y());
    ring_of[i] = -1;
    if (floor > -HUGE_VAL) {
      sum[i] = DiscFlux(image, u[i], v[i], window, 0);
      if (sum[i] < floor) continue;
    }
    ring_u[rings] = u[i];
    ring_v[rings] = v[i];
    windows[rings] = &window;
    ring_of[i] = rings++;
  }
  RingBackgrounds(image, ring_u.data(), ring_v.data(), windows.data(), rings, background.data());
  for (int i = 0; i < count; ++i) {
    const int r = ring_of[i];
    flux[i] = r < 0           ? sum[i]
              : background[r] ? DiscFlux(image, u[i], v[i], window, *background[r])
                              : 0.0;
    if (stop(i, flux[i])) return i + 1;
  }
  return count;
}

}  // namespace zenith::detect
