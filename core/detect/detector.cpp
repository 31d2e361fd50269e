// The pipeline: stages 1-6, then sub-pixel dot centroids, ID decode against the map,
// and the landmark's centre and in-image yaw.
#include "zenith/detect/detector.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <utility>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "zenith/geometry/homography.hpp"
#include "zenith/io/error.hpp"

#include "lanes.hpp"
#include "median_network.hpp"

namespace zenith::detect {

bool CentroidOptions::IsValid(std::string* why) const {
  auto fail = [why](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (!(window_pitch_fraction > 0.0 && window_pitch_fraction <= 0.5)) {
    return fail("centroid.window_pitch_fraction must be in (0, 0.5]");
  }
  if (iterations < 1 || iterations > 20) return fail("centroid.iterations must be in 1..20");
  return true;
}

bool CellCheckOptions::IsValid(std::string* why) const {
  if (!(absent_fraction >= 0.0 && absent_fraction < present_fraction && present_fraction <= 1.0 &&
        max_fraction >= 1.0 && between_fraction > 0.0 && window_pitch_fraction > 0.0 &&
        window_pitch_fraction <= 0.5)) {
    if (why)
      *why =
          "need 0 <= absent_fraction < present_fraction <= 1 <= max_fraction, window in (0, 0.5]";
    return false;
  }
  return true;
}

bool DetectorOptions::IsValid(std::string* why) const {
  std::string reason;
  const auto check = [&](bool ok, const char* stage) {
    if (!ok && why) *why = std::string(stage) + ": " + reason;
    return ok;
  };
  return check(threshold.IsValid(&reason), "threshold") && check(blobs.IsValid(&reason), "blobs") &&
         check(filter.IsValid(&reason), "filter") && check(grouping.IsValid(&reason), "grouping") &&
         check(reference.IsValid(&reason), "reference") && check(grid.IsValid(&reason), "grid") &&
         check(centroid.IsValid(&reason), "centroid") && check(cells.IsValid(&reason), "cells");
}

Detector::Detector(DetectorOptions options) : options_(std::move(options)) {
  std::string why;
  if (!options_.IsValid(&why)) throw InputError("detector options: " + why);
  UpdateGrouping();
}

void Detector::SetCamera(std::optional<CameraModel> camera) {
  camera_ = std::move(camera);
  UpdateGrouping();
}
void Detector::SetMap(std::optional<LandmarkMap> map) {
  map_ = std::move(map);
  UpdateGrouping();
}
void Detector::SetDefaultType(const std::string& name, const LandmarkType& type) {
  default_type_name_ = name;
  default_type_ = type;
  UpdateGrouping();
}

// A landmark's dots are at most 3 pitches from a neighbour (the references, when every
// data dot between them is missing): in dot diameters, 3 pitch / dot of its type, with a
// fifth to spare. LED boards (80 mm pitch, 10 mm LEDs) need 29, printed sheets 9. Dots
// are grouped where they are undistorted while their diameters are measured as captured,
// so with a camera model the reach grows by the lens's largest local magnification.
void Detector::UpdateGrouping() {
  grouping_ = options_.grouping;
  double ratio = default_type_.pitch_m / std::max(1e-6, default_type_.dot_diameter_m);
  if (map_) {
    for (const auto& l : map_->landmarks) {
      if (const LandmarkType* t = map_->FindType(l.type))
        ratio = std::max(ratio, t->pitch_m / std::max(1e-6, t->dot_diameter_m));
    }
  }
  double magnification = 1.0;
  if (camera_ && camera_->HasDistortion()) {
    // The undistortion's local scale on a 16 x 12 grid over the image, both axes.
    constexpr double kStep = 0.5;
    for (int j = 0; j <= 12; ++j) {
      for (int i = 0; i <= 16; ++i) {
        const Eigen::Vector2d p((camera_->width_px - 1) * i / 16.0,
                                (camera_->height_px - 1) * j / 12.0);
        const Eigen::Vector2d q = camera_->UndistortPixel(p);
        for (const Eigen::Vector2d& step : {Eigen::Vector2d(kStep, 0), Eigen::Vector2d(0, kStep)})
          magnification =
              std::max(magnification, (camera_->UndistortPixel(p + step) - q).norm() / kStep);
      }
    }
  }
  grouping_.link_factor = std::max(grouping_.link_factor, 3.6 * ratio) * magnification;
}

namespace {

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
const std::array<std::array<double, 2>, kRingSamples>& RingDirections() {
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
#if defined(__SSE2__)
    const __m128d sign = _mm_set1_pd(-0.0), half = _mm_set1_pd(0.5);
    __m128d farthest = _mm_setzero_pd();  // of |offset| before truncation, which keeps order
#endif
    for (int k = 0; k < kRingSamples; ++k) {
      const double rk = r + (k % 2 ? 1.5 : 0.75);
#if defined(__SSE2__)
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
#if defined(__SSE2__)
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
#if defined(__SSE2__)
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
#if defined(__SSE2__)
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
#if defined(__SSE2__)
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

// The median of at most kRingSamples values: the one with n / 2 smaller (ties broken by
// position). Branch-free counting beats std::nth_element threefold at this size.
int SmallMedian(const std::array<int, kRingSamples>& a, int n) {
  const int k = n / 2;
#if defined(__SSE2__)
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
#if defined(__SSE2__)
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
#if defined(__SSE2__)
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
#if defined(__SSE2__)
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
#if defined(__SSE2__)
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
#if defined(__SSE2__)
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
    const bool converged = (next - c).squaredNorm() < 1e-6;
    // A window that wanders more than its radius has lost its dot.
    if ((next - spot.center_px).norm() > radius) return spot;
    c = next;
    spot.center_px = c;
    if (converged) break;
  }
  return spot;
}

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

// Adds row[u, end) to `sum` sixteen bytes a step, the last step masked; reads stay
// within the row's `cols` bytes. Returns the first column not added.
inline int SumBytes(const std::uint8_t* row, int u, int end, int cols, int& sum) {
#if defined(__SSE2__)
  const __m128i zero = _mm_setzero_si128();
  __m128i total = zero;
  for (; u < end && u + 16 <= cols; u += 16) {
    const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + u));
    total = _mm_add_epi64(total, _mm_sad_epu8(_mm_and_si128(x, FirstLanes(end - u)), zero));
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
#if defined(__SSE2__)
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

double DiscFlux(const cv::Mat& image, int u0, int v0, const DiscWindow& window, int background) {
  return image.depth() == CV_8U ? DiscFlux<std::uint8_t>(image, u0, v0, window, background)
                                : DiscFlux<std::uint16_t>(image, u0, v0, window, background);
}

// Background-subtracted fluxes of `count` discs at the pixels nearest to `centres`, all
// with one window: flux[i] = 0 where the ring is wholly outside the image. Fluxes are
// measured in order, up to and including the first for which `stop(i, flux)` is true;
// returns how many were measured.
template <typename Stop>
int DiscFluxes(const cv::Mat& image, const Eigen::Vector2d* centres, int count,
               const DiscWindow& window, double* flux, Stop stop) {
  std::array<int, 16> u{}, v{};
  std::array<const Window*, 16> windows{};
  std::array<std::optional<int>, 16> background;
  for (int i = 0; i < count; ++i) {
    u[i] = RoundToInt(centres[i].x());
    v[i] = RoundToInt(centres[i].y());
    windows[i] = &window;
  }
  RingBackgrounds(image, u.data(), v.data(), windows.data(), count, background.data());
  for (int i = 0; i < count; ++i) {
    flux[i] = background[i] ? DiscFlux(image, u[i], v[i], window, *background[i]) : 0.0;
    if (stop(i, flux[i])) return i + 1;
  }
  return count;
}

}  // namespace

DetectionResult Detector::Detect(const cv::Mat& image) const {
  if (image.empty()) return {};
  if (image.channels() != 1 || (image.depth() != CV_8U && image.depth() != CV_16U)) {
    throw InputError("detector: expected an 8- or 16-bit single-channel image");
  }
  if (camera_ && (camera_->width_px != image.cols || camera_->height_px != image.rows)) {
    throw InputError("calibration is for " + std::to_string(camera_->width_px) + "x" +
                     std::to_string(camera_->height_px) + " images, the image is " +
                     std::to_string(image.cols) + "x" + std::to_string(image.rows));
  }
  DetectionResult result;
  result.threshold = ComputeThreshold(image, options_.threshold);
  const BlobResult blobs = ExtractBlobs(image, result.threshold, options_.blobs);
  result.blob_count = static_cast<int>(blobs.blobs.size());
  result.overflow = blobs.overflow;
  if (blobs.overflow) return result;

  const std::vector<int> kept = FilterBlobs(blobs.blobs, options_.filter);
  result.dot_count = static_cast<int>(kept.size());
  std::vector<Eigen::Vector2d> raw(kept.size()), points(kept.size());
  std::vector<double> diameters(kept.size()), flux(kept.size());
  for (std::size_t i = 0; i < kept.size(); ++i) {
    const Blob& b = blobs.blobs[kept[i]];
    raw[i] = b.centroid_px;
    points[i] = camera_ ? camera_->UndistortPixel(b.centroid_px) : b.centroid_px;
    diameters[i] = b.EquivalentDiameterPx();
    flux[i] = b.weight;
  }
  result.dot_candidates.reserve(kept.size());
  for (std::size_t i = 0; i < kept.size(); ++i)
    result.dot_candidates.push_back({raw[i], diameters[i]});
  // Ideal (fitting) geometry back to captured pixels.
  const auto to_raw = [this](const Eigen::Vector2d& p) -> Eigen::Vector2d {
    if (!camera_) return p;
    return camera_->NormalizedToPixel(camera_->Distort(camera_->PixelToNormalized(p)));
  };
  const auto inside = [&](const Eigen::Vector2d* p, int count, double margin) {
    bool all = true;
    for (int i = 0; i < count; ++i) {
      const Eigen::Vector2d q = to_raw(p[i]);
      all = all && q.x() >= margin && q.y() >= margin && q.x() <= image.cols - 1 - margin &&
            q.y() <= image.rows - 1 - margin;
    }
    return all;
  };

  const auto groups = GroupBlobs(points, diameters, grouping_);
  result.group_count = static_cast<int>(groups.size());

  struct Accepted {
    Detection detection;
    GridFit fit;
    std::uint16_t pattern = 0;
    std::array<Eigen::Vector2d, 16> cell_px;  // captured pixels: dot or predicted centre
    // The cells' ring medians at the pixels nearest to cell_px, with rings of cell_radius.
    std::array<std::optional<int>, 16> cell_background;
    double cell_radius = 0.0;
    double window_pitch_px = 0.0;  // the shorter of the two axes' pitches, captured pixels
    double reference_area = 0.0;   // of the parallelogram on the reference legs, fitting px^2
    bool known = false;
  };
  // The captured image's pitch along the grid's shorter axis at its centre.
  const auto ShorterAxisPitch = [&](const Eigen::Matrix3d& H) {
    const Eigen::Vector2d centre = to_raw(ApplyHomography(H, {1.5, 1.5}));
    const double x = (to_raw(ApplyHomography(H, {2.0, 1.5})) - centre).norm();
    const double y = (to_raw(ApplyHomography(H, {1.5, 2.0})) - centre).norm();
    return 2.0 * std::min(x, y);
  };
  std::vector<Accepted> accepted;
  for (const auto& group : groups) {
    for (const ReferenceTriple& triple :
         FindReferenceTriples(points, diameters, group, options_.reference)) {
      Accepted a;
      a.fit = FitGrid(points, flux, group, triple, options_.grid, inside);
      if (a.fit.verdict != GridVerdict::kOk) {
        result.rejected.push_back({raw[triple.b], ToString(a.fit.verdict)});
        continue;
      }
      // Windows are sized by the landmark's shorter axis in the captured image: a lens
      // (or a view without its calibration) compresses one axis more than the other.
      a.window_pitch_px = ShorterAxisPitch(a.fit.H_image_grid);
      {
        const Eigen::Vector2d ab = points[triple.b] - points[triple.a],
                              bc = points[triple.c] - points[triple.b];
        a.reference_area = std::abs(ab.x() * bc.y() - ab.y() * bc.x());
      }
      // Every cell from the image: flux at the predicted centre against the references'.
      // The window holds a dot with its blur (the references' blobs, 1.5 px more in
      // radius) and no more: where dots are far smaller than the pitch (LEDs), a
      // pitch-sized window would add the noise and the background error of many pixels.
      const double reference_diameter =
          MedianOfThree(diameters[triple.a], diameters[triple.b], diameters[triple.c]);
      const DiscWindow window(
          std::clamp(0.5 * reference_diameter + 1.5, 1.5,
                     std::max(1.5, options_.cells.window_pitch_fraction * a.window_pitch_px)));
      // Windows wider than half the short-axis pitch take light from the neighbouring
      // cells: too small a grid to check cell by cell.
      if (window.radius > 0.5 * a.window_pitch_px) {
        result.rejected.push_back({raw[triple.b], "too small to check its cells"});
        continue;
      }
      std::array<double, 16> cell_flux{};
      std::array<int, 16> cell_u{}, cell_v{};  // the pixels nearest to the cell centres
      for (int k = 0; k < kCellCount; ++k) {
        const Cell c = CellOfBit(k);
        a.cell_px[k] = a.fit.dot_of_cell[k] >= 0
                           ? raw[a.fit.dot_of_cell[k]]
                           : to_raw(ApplyHomography(a.fit.H_image_grid, Eigen::Vector2d(c.x, c.y)));
        cell_u[k] = RoundToInt(a.cell_px[k].x());
        cell_v[k] = RoundToInt(a.cell_px[k].y());
      }
      auto& cell_background = a.cell_background;
      a.cell_radius = window.radius;
      {
        std::array<const Window*, 16> windows;
        windows.fill(&window);
        RingBackgrounds(image, cell_u.data(), cell_v.data(), windows.data(), kCellCount,
                        cell_background.data());
      }
      const auto measure_cell = [&](int k) {
        cell_flux[k] = cell_background[k]
                           ? DiscFlux(image, cell_u[k], cell_v[k], window, *cell_background[k])
                           : 0.0;
      };
      // The references first; the other cells in bit order until the first problem.
      for (int k : {0, 3, 15}) measure_cell(k);
      double ref[3] = {cell_flux[0], cell_flux[3], cell_flux[15]};
      std::sort(ref, ref + 3);
      const char* problem = ref[1] > 0.0 ? nullptr : "no reference flux";
      for (int k = 0; k < kCellCount && !problem; ++k) {
        if (k != 0 && k != 3 && k != 15) measure_cell(k);
        const double relative = cell_flux[k] / ref[1];
        if (relative > options_.cells.max_fraction) {
          problem = "dots of unequal brightness";
        } else if (relative >= options_.cells.present_fraction) {
          a.pattern |= static_cast<std::uint16_t>(1u << k);
        } else if (relative > options_.cells.absent_fraction) {
          problem = "uncertain cell";
        }
      }
      if (!problem && (a.pattern & kReferenceMask) != kReferenceMask)
        problem = "reference dot too faint";
      if (!problem && (a.pattern & kOrientationMask)) problem = "orientation cell lit";
      // The threshold must have seen a data dot too, as grouping assumes (three
      // references and one data dot): three blobs fit any affine grid exactly, and cells
      // lit by flux alone at such a grid are too weak a proof of a landmark.
      if (!problem && (a.fit.pattern & ~kReferenceMask) == 0)
        problem = "no data dot seen as a blob";

      if (problem) {
        result.rejected.push_back({raw[triple.b], problem});
        continue;
      }
      // The ID: under the default type without a map; with a map, under each of its
      // types' handedness, and it must be in the map with that type.
      Detection& d = a.detection;
      if (!map_) {
        const DecodeResult decoded = DecodePattern(a.pattern, default_type_.mirrored);
        if (decoded.status != DecodeStatus::kOk) {
          result.rejected.push_back({raw[triple.b], ToString(decoded.status)});
          continue;
        }
        d.id = decoded.id;
        d.type = default_type_name_;
        a.known = true;
      } else {
        int matches = 0;
        const DecodeResult plain = DecodePattern(a.pattern, false);
        for (bool mirrored : {false, true}) {
          const DecodeResult decoded = DecodePattern(a.pattern, mirrored);
          if (decoded.status != DecodeStatus::kOk) continue;
          const MapLandmark* entry = map_->Find(decoded.id);
          if (!entry || map_->FindType(entry->type)->mirrored != mirrored) continue;
          ++matches;
          d.id = decoded.id;
          d.type = entry->type;
        }
        if (matches > 1) {
          result.rejected.push_back({raw[triple.b], "ambiguous: matches two map entries"});
          continue;
        }
        if (matches == 0) {
          if (plain.status != DecodeStatus::kOk) {
            result.rejected.push_back({raw[triple.b], ToString(plain.status)});
            continue;
          }
          d.id = plain.id;
          d.type = default_type_name_;
        }
        a.known = matches == 1;
      }
      // Between the cells a landmark is dark; light there is a lamp or a patch of sun.
      const DiscWindow between_window(
          std::max(1.0, std::min(window.radius, 0.3 * a.window_pitch_px)));
      std::array<Eigen::Vector2d, 9> between;
      for (int i = 0; i < 9; ++i) {
        between[i] =
            to_raw(ApplyHomography(a.fit.H_image_grid, Eigen::Vector2d(i % 3 + 0.5, i / 3 + 0.5)));
      }
      std::array<double, 9> between_flux{};
      const double between_limit = options_.cells.between_fraction * ref[1];
      DiscFluxes(image, between.data(), 9, between_window, between_flux.data(),
                 [&](int, double flux) {
                   if (flux > between_limit) problem = "light between the cells";
                   return problem != nullptr;
                 });
      if (problem) {
        result.rejected.push_back({raw[triple.b], problem});
        continue;
      }
      accepted.push_back(std::move(a));
    }
  }

  // Candidates that claim a common dot compete. A landmark's references span its whole
  // grid, 3 x 3 pitches: the largest area any right triangle of its own dots has. A
  // triangle of the same dots that also passed (legs of 3 and 2 pitches, seen through
  // a compressing lens) spans less and gives way; where neither spans clearly more
  // (kClearlyLarger), both are ambiguous.
  constexpr double kClearlyLarger = 1.2;
  std::vector<int> claimant(points.size(), -1);  // the first candidate claiming each dot
  std::vector<bool> beaten(accepted.size(), false), tied(accepted.size(), false);
  for (std::size_t i = 0; i < accepted.size(); ++i) {
    for (int g : accepted[i].fit.dot_of_cell) {
      if (g < 0) continue;
      if (claimant[g] < 0) {
        claimant[g] = static_cast<int>(i);
        continue;
      }
      const std::size_t j = static_cast<std::size_t>(claimant[g]);
      if (j == i) continue;
      const double area_i = accepted[i].reference_area, area_j = accepted[j].reference_area;
      if (area_i > kClearlyLarger * area_j) {
        beaten[j] = true;
        claimant[g] = static_cast<int>(i);
      } else if (area_j > kClearlyLarger * area_i) {
        beaten[i] = true;
      } else {
        tied[i] = tied[j] = true;
      }
    }
  }
  result.landmarks.reserve(accepted.size());
  std::vector<Eigen::Vector2d> grid, fitted;  // one landmark's dots, for its homography
  grid.reserve(kCellCount);
  fitted.reserve(kCellCount);
  for (std::size_t i = 0; i < accepted.size(); ++i) {
    Accepted& a = accepted[i];
    if (beaten[i] || tied[i]) {
      result.rejected.push_back(
          {to_raw(ApplyHomography(a.fit.H_image_grid, {1.5, 1.5})),
           tied[i] ? "ambiguous: shares dots" : "smaller than a candidate sharing its dots"});
      continue;
    }
    Detection& d = a.detection;
    d.pitch_px = a.fit.pitch_px;
    d.rms_cells = a.fit.rms_cells;
    grid.clear();
    fitted.clear();
    d.dots.reserve(kCellCount);
    const double radius_cap =
        std::max(1.5, options_.centroid.window_pitch_fraction * a.window_pitch_px);
    // The dots are alike (one size printed or fitted), and so are their windows: from the
    // median blob diameter, robust to a blob grown by a speck or shrunk by noise. Cells
    // lit without a blob take the cap.
    std::array<double, kCellCount> dot_diameters{};
    int blob_dots = 0;
    for (int g : a.fit.dot_of_cell) {
      if (g >= 0) dot_diameters[blob_dots++] = diameters[g];
    }
    std::nth_element(dot_diameters.begin(), dot_diameters.begin() + blob_dots / 2,
                     dot_diameters.begin() + blob_dots);
    const double dot_radius =
        blob_dots ? std::max(1.5, std::min(radius_cap, 0.5 * dot_diameters[blob_dots / 2] + 1.5))
                  : radius_cap;
    // The dots to re-measure, with their windows. Their first backgrounds are the cells'
    // where the rings are alike (the same radius about the same pixel), the others' all
    // at once.
    std::array<int, 16> refined{}, start_u{}, start_v{}, ring_of{};
    std::array<const Window*, 16> refine_windows{}, ring_windows{};
    std::array<std::optional<int>, 16> start_background;
    WindowCache refine_cache;
    int refine_count = 0, ring_count = 0;
    for (int k = 0; k < kCellCount; ++k) {
      const int g = a.fit.dot_of_cell[k];
      if (!(a.pattern & (1u << k)) || !(options_.centroid.refine || g < 0)) continue;
      const double radius = g < 0 ? radius_cap : dot_radius;
      const int i = refine_count++;
      refined[i] = k;
      refine_windows[i] = &refine_cache.Get(radius);
      if (radius == a.cell_radius) {
        start_background[i] = a.cell_background[k];
        continue;
      }
      const int j = ring_count++;
      ring_of[j] = i;
      ring_windows[j] = refine_windows[i];
      start_u[j] = RoundToInt(a.cell_px[k].x());
      start_v[j] = RoundToInt(a.cell_px[k].y());
    }
    std::array<std::optional<int>, 16> ring_background;
    RingBackgrounds(image, start_u.data(), start_v.data(), ring_windows.data(), ring_count,
                    ring_background.data());
    for (int j = 0; j < ring_count; ++j) start_background[ring_of[j]] = ring_background[j];
    for (int k = 0, i = 0; k < kCellCount; ++k) {
      if (!(a.pattern & (1u << k))) continue;
      Eigen::Vector2d c = a.cell_px[k];
      if (i < refine_count && refined[i] == k) {
        c = Measure(image, c, *refine_windows[i], options_.centroid.iterations, true,
                    start_background[i])
                .center_px;
        ++i;
      }
      d.dots.push_back({k, c});
      const Cell cell = CellOfBit(k);
      grid.emplace_back(cell.x, cell.y);
      fitted.push_back(camera_ ? camera_->UndistortPixel(c) : c);
    }
    const Eigen::Matrix3d H = FitProjectiveOrAffine(grid, fitted).value_or(a.fit.H_image_grid);
    d.center_px = to_raw(ApplyHomography(H, {1.5, 1.5}));
    const Eigen::Vector2d ahead = to_raw(ApplyHomography(H, {1.5 + 1e-3, 1.5}));
    d.yaw_image_rad = std::atan2(ahead.y() - d.center_px.y(), ahead.x() - d.center_px.x());
    (a.known ? result.landmarks : result.unknown).push_back(std::move(d));
  }
  return result;
}

}  // namespace zenith::detect
