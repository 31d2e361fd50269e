// Detection stage 1: the brightness level that separates dots from the background.
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace zenith::detect {

struct ThresholdOptions {
  enum class Mode {
    kFixed,      // use fixed_level_dn
    kAutomatic,  // from the image statistics, every frame
  };
  Mode mode = Mode::kAutomatic;
  // Level in image DN (8-bit: 0..255; 16-bit images: their own range) for kFixed.
  double fixed_level_dn = 100.0;
  // kAutomatic: level = background + max(min_contrast, noise_k * noise), where background
  // is the median and noise the MAD-derived sigma of a subsampled image. Raising
  // min_contrast_fraction (of full scale) rejects more faint clutter but loses dim dots
  // at the edge of the illuminator's beam.
  double min_contrast_fraction = 0.12;
  double noise_k = 8.0;
  // Every sample_stride-th pixel of every sample_stride-th row feeds the statistics.
  int sample_stride = 4;

  bool IsValid(std::string* why) const;
};

struct ThresholdResult {
  double level_dn = 0.0;       // pixels >= level are bright
  double background_dn = 0.0;  // median of the samples
  double noise_dn = 0.0;       // robust standard deviation of the background
  double full_scale_dn = 255.0;
};

// image: CV_8UC1 or CV_16UC1 (16-bit full scale taken as the image's maximum-bit range,
// i.e. 4095 when no sample exceeds it, else 65535).
ThresholdResult ComputeThreshold(const cv::Mat& image, const ThresholdOptions& options);

}  // namespace zenith::detect
