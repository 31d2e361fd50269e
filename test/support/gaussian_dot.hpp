// A blurred dot drawn into a float image: peak_dn * exp(-r^2 / (2 sigma^2)), added over the
// pixels within 5 sigma of its centre (beyond, under 4e-6 of the peak).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

namespace zenith::test {

inline void AddGaussianDot(cv::Mat& image_f32, const Eigen::Vector2d& centre_px, double peak_dn,
                           double sigma_px) {
  CV_Assert(image_f32.type() == CV_32F);
  const int reach = static_cast<int>(std::ceil(5.0 * sigma_px));
  const int u0 = std::max(0, static_cast<int>(centre_px.x()) - reach),
            u1 = std::min(image_f32.cols - 1, static_cast<int>(centre_px.x()) + reach + 1);
  const int v0 = std::max(0, static_cast<int>(centre_px.y()) - reach),
            v1 = std::min(image_f32.rows - 1, static_cast<int>(centre_px.y()) + reach + 1);
  for (int v = v0; v <= v1; ++v) {
    for (int u = u0; u <= u1; ++u) {
      const double d2 =
          (u - centre_px.x()) * (u - centre_px.x()) + (v - centre_px.y()) * (v - centre_px.y());
      image_f32.at<float>(v, u) +=
          static_cast<float>(peak_dn * std::exp(-d2 / (2.0 * sigma_px * sigma_px)));
    }
  }
}

}  // namespace zenith::test
