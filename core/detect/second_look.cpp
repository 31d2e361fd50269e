// Stage 11: the second look, at half resolution and smoothed at full resolution.
#include "second_look.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>

#include "simd.hpp"
#if defined(ZENITH_SSE2)
#include <emmintrin.h>
#endif

namespace zenith::detect {

CameraModel HalfResolutionCamera(const CameraModel& camera, const cv::Rect& region) {
  CameraModel half = camera;
  half.width_px = region.width / 2;
  half.height_px = region.height / 2;
  half.fx_px = 0.5 * camera.fx_px;
  half.fy_px = 0.5 * camera.fy_px;
  half.cx_px = 0.5 * (camera.cx_px - 0.5 - region.x);
  half.cy_px = 0.5 * (camera.cy_px - 0.5 - region.y);
  return half;
}

namespace {

// The median of the pixels on the rectangle's outline: the background around a
// landmark (its dots lie inside).
double OutlineMedian(const cv::Mat& image, const cv::Rect& r) {
  std::vector<double> values;
  values.reserve(2 * (r.width + r.height));
  const auto at = [&](int u, int v) -> double {
    return image.depth() == CV_8U ? image.at<std::uint8_t>(v, u) : image.at<std::uint16_t>(v, u);
  };
  for (int u = r.x; u < r.x + r.width; ++u) {
    values.push_back(at(u, r.y));
    values.push_back(at(u, r.y + r.height - 1));
  }
  for (int v = r.y + 1; v + 1 < r.y + r.height; ++v) {
    values.push_back(at(r.x, v));
    values.push_back(at(r.x + r.width - 1, v));
  }
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

// Paints the landmarks found over with the background around them: the box of their
// dots, a pitch wider on every side (their blur). Pixel (u, v) of `image` covers the
// captured pixels origin + scale * (u, v) .. + scale - 1.
void PaintOverFound(cv::Mat& image, const std::vector<const Detection*>& found, int scale,
                    const cv::Point& origin) {
  const cv::Rect bounds(0, 0, image.cols, image.rows);
  const auto to_image = [&](double full, int o) {
    return static_cast<int>(std::floor((full - 0.5 - o) / scale));
  };
  for (const Detection* d : found) {
    double u0 = d->center_px.x(), u1 = u0, v0 = d->center_px.y(), v1 = v0;
    for (const DetectedDot& dot : d->dots) {
      u0 = std::min(u0, dot.center_px.x());
      u1 = std::max(u1, dot.center_px.x());
      v0 = std::min(v0, dot.center_px.y());
      v1 = std::max(v1, dot.center_px.y());
    }
    const double margin = d->pitch_px;
    const cv::Rect box =
        cv::Rect(
            cv::Point(to_image(u0 - margin, origin.x), to_image(v0 - margin, origin.y)),
            cv::Point(to_image(u1 + margin, origin.x) + 2, to_image(v1 + margin, origin.y) + 2)) &
        bounds;
    if (box.width < 3 || box.height < 3) continue;
    image(box).setTo(cv::Scalar(OutlineMedian(image, box)));
  }
}

}  // namespace

cv::Mat HalfResolution(const cv::Mat& image, const cv::Rect& region,
                       const std::vector<const Detection*>& found) {
  cv::Mat half;
  cv::resize(image(region), half, cv::Size(region.width / 2, region.height / 2), 0, 0,
             cv::INTER_AREA);
  PaintOverFound(half, found, 2, region.tl());
  return half;
}

namespace {

// The 3-tap Gaussian of sigma_px in 256ths, {w0, w1} for {w1, w0, w1}: they sum to 256.
std::array<int, 2> GaussianTaps(double sigma_px) {
  const cv::Mat kernel = cv::getGaussianKernel(3, sigma_px, CV_64F);
  const int w1 = static_cast<int>(std::lround(256.0 * kernel.at<double>(0)));
  return {256 - 2 * w1, w1};
}

// The separable 3 x 3 Gaussian in integers, rounded once at the end: along the rows
// into H (the sum over 4, a quarter DN), then down the columns back to T, edges
// replicated. For 8-bit pixels every step fits the SSE2 lanes (a row sum <= 255 * 256,
// a quarter of it and two added <= 32640, a column sum < 2^23), so they compute exactly
// what the loops do. (OpenCV's GaussianBlur took about 100 us a 640 x 480 frame here,
// most of it waking its threads; fresh buffers each frame cost their page faults.)
template <typename T, typename H>
H RowTap(std::array<int, 2> w, unsigned a, unsigned b, unsigned c) {
  return static_cast<H>((w[1] * (a + c) + w[0] * b + 2u) >> 2);
}
template <typename T, typename H>
T ColumnTap(std::array<int, 2> w, std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  return static_cast<T>((w[1] * (a + c) + w[0] * b + (1u << 13)) >> 14);
}

template <typename T, typename H>
void SmoothRow(const T* row, H* out, int n, std::array<int, 2> w) {
  if (n == 1) {
    out[0] = RowTap<T, H>(w, row[0], row[0], row[0]);
    return;
  }
  out[0] = RowTap<T, H>(w, row[0], row[0], row[1]);
  int u = 1;
#if defined(ZENITH_SSE2)
  if constexpr (sizeof(T) == 1) {
    const __m128i zero = _mm_setzero_si128(), two = _mm_set1_epi16(2);
    const __m128i w0 = _mm_set1_epi16(static_cast<short>(w[0]));
    const __m128i w1 = _mm_set1_epi16(static_cast<short>(w[1]));
    const auto load = [&](const T* p) {
      return _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)), zero);
    };
    for (; u + 9 <= n; u += 8) {
      const __m128i sum =
          _mm_add_epi16(_mm_mullo_epi16(_mm_add_epi16(load(row + u - 1), load(row + u + 1)), w1),
                        _mm_mullo_epi16(load(row + u), w0));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + u),
                       _mm_srli_epi16(_mm_add_epi16(sum, two), 2));
    }
  }
#endif
  for (; u + 1 < n; ++u) out[u] = RowTap<T, H>(w, row[u - 1], row[u], row[u + 1]);
  out[n - 1] = RowTap<T, H>(w, row[n - 2], row[n - 1], row[n - 1]);
}

template <typename T, typename H>
void SmoothColumn(const H* above, const H* row, const H* below, T* out, int n,
                  std::array<int, 2> w) {
  int u = 0;
#if defined(ZENITH_SSE2)
  if constexpr (sizeof(T) == 1) {
    const __m128i pair = _mm_set1_epi32((w[0] << 16) | w[1]);  // (a + c) * w1 + b * w0
    const __m128i half = _mm_set1_epi32(1 << 13);
    const auto load = [](const H* p) {
      return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
    };
    for (; u + 8 <= n; u += 8) {
      const __m128i outer = _mm_add_epi16(load(above + u), load(below + u)), centre = load(row + u);
      const __m128i lo = _mm_srai_epi32(
          _mm_add_epi32(_mm_madd_epi16(_mm_unpacklo_epi16(outer, centre), pair), half), 14);
      const __m128i hi = _mm_srai_epi32(
          _mm_add_epi32(_mm_madd_epi16(_mm_unpackhi_epi16(outer, centre), pair), half), 14);
      const __m128i words = _mm_packs_epi32(lo, hi);
      _mm_storel_epi64(reinterpret_cast<__m128i*>(out + u), _mm_packus_epi16(words, words));
    }
  }
#endif
  for (; u < n; ++u) out[u] = ColumnTap<T, H>(w, above[u], row[u], below[u]);
}

template <typename T, typename H>
void Smooth(const cv::Mat& src, cv::Mat& across, cv::Mat& dst, std::array<int, 2> w) {
  for (int v = 0; v < src.rows; ++v) SmoothRow<T, H>(src.ptr<T>(v), across.ptr<H>(v), src.cols, w);
  for (int v = 0; v < src.rows; ++v) {
    SmoothColumn<T, H>(across.ptr<H>(std::max(0, v - 1)), across.ptr<H>(v),
                       across.ptr<H>(std::min(src.rows - 1, v + 1)), dst.ptr<T>(v), src.cols, w);
  }
}

}  // namespace

cv::Mat Smoothed(const cv::Mat& image, double sigma_px,
                 const std::vector<const Detection*>& found) {
  // Kept per thread from frame to frame: the same size every frame, no page faults. The
  // image returned shares the thread's buffer until its next call.
  thread_local cv::Mat painted, across, smoothed;
  image.copyTo(painted);
  PaintOverFound(painted, found, 1, cv::Point(0, 0));
  const std::array<int, 2> taps = GaussianTaps(sigma_px);
  smoothed.create(image.size(), image.type());
  if (image.depth() == CV_16U) {
    across.create(image.size(), CV_32SC1);
    Smooth<std::uint16_t, std::uint32_t>(painted, across, smoothed, taps);
  } else {
    across.create(image.size(), CV_16UC1);
    Smooth<std::uint8_t, std::uint16_t>(painted, across, smoothed, taps);
  }
  return smoothed;
}

double SmoothingNoiseGain(double sigma_px) {
  // Separable: the noise scales by the 1-D taps' sum of squares (the square root of the
  // 2-D kernel's).
  const std::array<int, 2> taps = GaussianTaps(sigma_px);
  return (taps[0] * taps[0] + 2.0 * taps[1] * taps[1]) / (256.0 * 256.0);
}

Detection ToFullResolution(Detection half, const cv::Rect& region) {
  const Eigen::Vector2d origin(region.x + 0.5, region.y + 0.5);
  half.center_px = 2.0 * half.center_px + origin;
  half.pitch_px *= 2.0;
  for (DetectedDot& dot : half.dots) dot.center_px = 2.0 * dot.center_px + origin;
  return half;
}

}  // namespace zenith::detect
