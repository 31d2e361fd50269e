// Stage 1: per-tile threshold levels from subsampled tile statistics.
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
  if (!std::isfinite(fixed_level_dn) || fixed_level_dn < 1)
    return fail("fixed_level_dn must be >= 1");
  if (!(min_contrast_fraction > 0.0 && min_contrast_fraction < 1.0))
    return fail("min_contrast_fraction must be in (0, 1)");
  if (!(noise_k >= 0.0)) return fail("noise_k must be >= 0");
  if (tile_px < 16 || tile_px % 16 != 0 || tile_px > 256)
    return fail("tile_px must be a multiple of 16 in 16..256");
  if (sample_stride < 1 || sample_stride > tile_px)
    return fail("sample_stride must be in 1..tile_px");
  return true;
}

namespace {

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

template <typename T>
void TileStatistics(const cv::Mat& image, int tile, int stride, int tiles_x, int tiles_y,
                    std::vector<double>& low, std::vector<double>& spread, int* max_value) {
  std::vector<int> samples;
  for (int ty = 0; ty < tiles_y; ++ty) {
    for (int tx = 0; tx < tiles_x; ++tx) {
      samples.clear();
      const int v_end = std::min(image.rows, (ty + 1) * tile),
                u_end = std::min(image.cols, (tx + 1) * tile);
      for (int v = ty * tile + stride / 2; v < v_end; v += stride) {
        const T* row = image.ptr<T>(v);
        for (int u = tx * tile + stride / 2; u < u_end; u += stride) samples.push_back(row[u]);
      }
      if (samples.empty()) samples.push_back(image.ptr<T>(ty * tile)[tx * tile]);
      // The median as the background (it follows the slope of a sunlight patch), its
      // distance to the 25th percentile as the noise spread (0.674 sigma for Gaussian noise).
      const auto quarter = samples.begin() + samples.size() / 4,
                 half = samples.begin() + samples.size() / 2;
      std::nth_element(samples.begin(), half, samples.end());
      std::nth_element(samples.begin(), quarter, half);
      low[ty * tiles_x + tx] = *half;
      spread[ty * tiles_x + tx] = *half - *quarter;
      for (int s : samples) *max_value = std::max(*max_value, s);
    }
  }
}

}  // namespace

ThresholdResult ComputeThreshold(const cv::Mat& image, const ThresholdOptions& options) {
  ThresholdResult result;
  const int tile = options.tile_px;
  result.tile_px = tile;
  result.tiles_x = std::max(1, (image.cols + tile - 1) / tile);
  result.tiles_y = std::max(1, (image.rows + tile - 1) / tile);
  const int n = result.tiles_x * result.tiles_y;
  const bool is16 = image.depth() == CV_16U;
  std::vector<double> low(n, 0.0), spread(n, 0.0);
  int max_value = 0;
  if (!image.empty()) {
    if (is16) {
      TileStatistics<std::uint16_t>(image, tile, options.sample_stride, result.tiles_x,
                                    result.tiles_y, low, spread, &max_value);
    } else {
      TileStatistics<std::uint8_t>(image, tile, options.sample_stride, result.tiles_x,
                                   result.tiles_y, low, spread, &max_value);
    }
  }
  result.full_scale_dn = !is16               ? 255.0
                         : max_value <= 1023 ? 1023.0
                         : max_value <= 4095 ? 4095.0
                                             : 65535.0;
  // Median of the 3 x 3 tiles around each tile.
  result.tile_background_dn.resize(n);
  std::array<double, 9> window{};
  for (int ty = 0; ty < result.tiles_y; ++ty) {
    for (int tx = 0; tx < result.tiles_x; ++tx) {
      int count = 0;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = tx + dx, y = ty + dy;
          if (x >= 0 && y >= 0 && x < result.tiles_x && y < result.tiles_y)
            window[count++] = low[y * result.tiles_x + x];
        }
      }
      std::nth_element(window.begin(), window.begin() + count / 2, window.begin() + count);
      result.tile_background_dn[ty * result.tiles_x + tx] = static_cast<float>(window[count / 2]);
    }
  }
  // Quantisation makes the spread of clean 8-bit noise 0 or 1 DN: at least half a DN.
  result.noise_dn = std::max(0.5, Median(spread)) / 0.6745;
  result.background_dn = Median(
      std::vector<double>(result.tile_background_dn.begin(), result.tile_background_dn.end()));
  const double contrast = std::max(options.min_contrast_fraction * result.full_scale_dn,
                                   options.noise_k * result.noise_dn);
  result.tile_level_dn.resize(n);
  for (int i = 0; i < n; ++i) {
    const double level = options.mode == ThresholdOptions::Mode::kFixed
                             ? options.fixed_level_dn
                             : std::ceil(result.tile_background_dn[i] + contrast);
    // Saturated pixels are always bright, so a lamp stays one blob across tiles.
    result.tile_level_dn[i] = static_cast<int>(std::clamp(level, 1.0, result.full_scale_dn));
  }
  result.level_dn = options.mode == ThresholdOptions::Mode::kFixed
                        ? options.fixed_level_dn
                        : std::ceil(result.background_dn + contrast);
  return result;
}

}  // namespace zenith::detect
