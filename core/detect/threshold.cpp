// Stage 1: threshold level from a subsampled histogram (median background, MAD noise).
#include "zenith/detect/threshold.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace zenith::detect {

bool ThresholdOptions::IsValid(std::string* why) const {
  auto fail = [why](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (!std::isfinite(fixed_level_dn) || fixed_level_dn < 1) return fail("fixed_level_dn must be >= 1");
  if (!(min_contrast_fraction > 0.0 && min_contrast_fraction < 1.0)) return fail("min_contrast_fraction must be in (0, 1)");
  if (!(noise_k >= 0.0)) return fail("noise_k must be >= 0");
  if (sample_stride < 1 || sample_stride > 64) return fail("sample_stride must be in 1..64");
  return true;
}

namespace {

// Median and MAD from a histogram whose bin i holds values in [i * bin_dn, (i + 1) * bin_dn).
void MedianAndMad(const std::vector<int>& histogram, long long total, double bin_dn, double* median,
                  double* mad) {
  long long cumulative = 0;
  int m = 0;
  for (; m < static_cast<int>(histogram.size()); ++m) {
    cumulative += histogram[m];
    if (2 * cumulative >= total) break;
  }
  // Widen a window around the median bin until it holds half of the samples.
  long long inside = histogram[m];
  int r = 0;
  const int n = static_cast<int>(histogram.size());
  while (2 * inside < total && (m - r > 0 || m + r < n - 1)) {
    ++r;
    if (m - r >= 0) inside += histogram[m - r];
    if (m + r < n) inside += histogram[m + r];
  }
  *median = (m + 0.5) * bin_dn;
  *mad = std::max(0.5, static_cast<double>(r)) * bin_dn;
}

}  // namespace

ThresholdResult ComputeThreshold(const cv::Mat& image, const ThresholdOptions& options) {
  ThresholdResult result;
  const bool is16 = image.depth() == CV_16U;
  const int shift = is16 ? 4 : 0;  // 16-bit values share 4096 bins
  std::vector<int> histogram(is16 ? 4096 : 256, 0);
  long long total = 0;
  int max_value = 0;
  const int s = options.sample_stride;
  for (int v = s / 2; v < image.rows; v += s) {
    if (is16) {
      const auto* row = image.ptr<std::uint16_t>(v);
      for (int u = s / 2; u < image.cols; u += s) {
        ++histogram[row[u] >> shift];
        max_value = std::max<int>(max_value, row[u]);
      }
    } else {
      const auto* row = image.ptr<std::uint8_t>(v);
      for (int u = s / 2; u < image.cols; u += s) ++histogram[row[u]];
    }
    total += (image.cols - s / 2 + s - 1) / s;
  }
  result.full_scale_dn = !is16 ? 255.0 : max_value <= 1023 ? 1023.0 : max_value <= 4095 ? 4095.0 : 65535.0;
  if (total == 0) {  // an image smaller than the stride: no statistics
    result.level_dn = options.mode == ThresholdOptions::Mode::kFixed ? options.fixed_level_dn
                                                                     : result.full_scale_dn / 2;
    return result;
  }
  double median = 0.0, mad = 0.0;
  MedianAndMad(histogram, total, is16 ? 16.0 : 1.0, &median, &mad);
  result.background_dn = median;
  result.noise_dn = 1.4826 * mad;
  if (options.mode == ThresholdOptions::Mode::kFixed) {
    result.level_dn = options.fixed_level_dn;
  } else {
    const double contrast = std::max(options.min_contrast_fraction * result.full_scale_dn,
                                     options.noise_k * result.noise_dn);
    result.level_dn = std::min(result.full_scale_dn, std::ceil(median + contrast));
  }
  return result;
}

}  // namespace zenith::detect
