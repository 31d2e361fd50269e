// Stage 11: the second look, at half resolution and smoothed at full resolution.
#include "second_look.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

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

cv::Mat Smoothed(const cv::Mat& image, double sigma_px,
                 const std::vector<const Detection*>& found) {
  cv::Mat painted = image.clone(), smoothed;
  PaintOverFound(painted, found, 1, cv::Point(0, 0));
  cv::GaussianBlur(painted, smoothed, cv::Size(3, 3), sigma_px, sigma_px, cv::BORDER_REPLICATE);
  return smoothed;
}

double SmoothingNoiseGain(double sigma_px) {
  const cv::Mat kernel = cv::getGaussianKernel(3, sigma_px, CV_64F);
  // Separable: the 2-D kernel's sum of squares is the 1-D one's squared, and the noise
  // scales by its square root.
  return kernel.dot(kernel);
}

Detection ToFullResolution(Detection half, const cv::Rect& region) {
  const Eigen::Vector2d origin(region.x + 0.5, region.y + 0.5);
  half.center_px = 2.0 * half.center_px + origin;
  half.pitch_px *= 2.0;
  for (DetectedDot& dot : half.dots) dot.center_px = 2.0 * dot.center_px + origin;
  return half;
}

}  // namespace zenith::detect
