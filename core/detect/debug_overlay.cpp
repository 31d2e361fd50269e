// The commissioning overlay: blobs, accepted landmarks, rejected candidates with reasons.
#include "zenith/detect/debug_overlay.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace zenith::detect {

namespace {

const cv::Scalar kBlob(0, 220, 255), kDot(0, 255, 0), kAxisX(0, 0, 255), kAxisY(0, 255, 0);
const cv::Scalar kKnown(80, 255, 80), kUnknown(0, 160, 255), kRejected(60, 60, 255);

// Grey to 8-bit BGR, stretched from the median to the 99.9th percentile so that a dim
// frame shows its dots and a bright one keeps its lamps.
cv::Mat Stretched(const cv::Mat& image) {
  cv::Mat grey;
  image.convertTo(grey, CV_32F);
  std::vector<float> values(grey.begin<float>(), grey.end<float>());
  if (values.empty()) return {};
  const auto at = [&values](double q) {
    auto it = values.begin() + static_cast<std::ptrdiff_t>(q * (values.size() - 1));
    std::nth_element(values.begin(), it, values.end());
    return *it;
  };
  const float low = at(0.5), high = std::max(at(0.999), low + 1.0f);
  cv::Mat out;
  grey.convertTo(out, CV_8U, 255.0 / (high - low), -low * 255.0 / (high - low));
  cv::cvtColor(out, out, cv::COLOR_GRAY2BGR);
  return out;
}

cv::Point ToPoint(const Eigen::Vector2d& p, double scale) {
  // Sub-pixel drawing: 4 fractional bits, pixel centres at integer coordinates.
  return {static_cast<int>(std::lround((p.x() + 0.5) * scale * 16 - 8)),
          static_cast<int>(std::lround((p.y() + 0.5) * scale * 16 - 8))};
}

void DrawLandmark(cv::Mat& out, const Detection& d, double scale, const cv::Scalar& colour) {
  constexpr int kShift = 4;
  for (const auto& dot : d.dots)
    cv::circle(out, ToPoint(dot.center_px, scale), static_cast<int>(2.0 * scale * 16), kDot, 1,
               cv::LINE_AA, kShift);
  const double length = 1.5 * d.pitch_px;
  const Eigen::Vector2d x(std::cos(d.yaw_image_rad), std::sin(d.yaw_image_rad));
  const Eigen::Vector2d y(-x.y(), x.x());  // +Y turns clockwise on screen from +X
  cv::arrowedLine(out, ToPoint(d.center_px, scale), ToPoint(d.center_px + length * x, scale),
                  kAxisX, 1, cv::LINE_AA, kShift, 0.25);
  cv::arrowedLine(out, ToPoint(d.center_px, scale), ToPoint(d.center_px + length * y, scale),
                  kAxisY, 1, cv::LINE_AA, kShift, 0.25);
  const cv::Point label(static_cast<int>((d.center_px.x() + 2.2 * d.pitch_px) * scale),
                        static_cast<int>((d.center_px.y() - 2.2 * d.pitch_px) * scale));
  cv::putText(out, std::to_string(d.id), label, cv::FONT_HERSHEY_SIMPLEX, 0.45, colour, 1,
              cv::LINE_AA);
}

}  // namespace

cv::Mat DrawDebugOverlay(const cv::Mat& image, const DetectionResult& result) {
  cv::Mat out = Stretched(image);
  if (out.empty()) return out;
  const double scale = image.cols < 1024 ? 2.0 : 1.0;
  if (scale != 1.0) cv::resize(out, out, cv::Size(), scale, scale, cv::INTER_NEAREST);
  constexpr int kShift = 4;
  for (const auto& blob : result.dot_candidates) {
    cv::circle(out, ToPoint(blob.center_px, scale),
               static_cast<int>(std::max(1.0, 0.5 * blob.diameter_px + 1.0) * scale * 16), kBlob, 1,
               cv::LINE_AA, kShift);
  }
  for (const auto& d : result.landmarks) DrawLandmark(out, d, scale, kKnown);
  for (const auto& d : result.unknown) DrawLandmark(out, d, scale, kUnknown);
  // One label per place and reason; none inside a landmark found (the smaller triangles
  // of its own dots, tried and rejected on the way).
  std::vector<std::pair<cv::Point, const char*>> drawn;
  const auto inside_found = [&](const Eigen::Vector2d& p) {
    for (const auto* list : {&result.landmarks, &result.unknown})
      for (const auto& d : *list)
        if ((p - d.center_px).norm() < 2.5 * d.pitch_px) return true;
    return false;
  };
  for (const auto& r : result.rejected) {
    if (inside_found(r.center_px)) continue;
    const cv::Point p = ToPoint(r.center_px, scale);
    const bool seen = std::any_of(drawn.begin(), drawn.end(), [&](const auto& e) {
      return std::abs(e.first.x - p.x) < 6 * 16 * scale &&
             std::abs(e.first.y - p.y) < 6 * 16 * scale && std::strcmp(e.second, r.reason) == 0;
    });
    if (seen) continue;
    drawn.emplace_back(p, r.reason);
    cv::drawMarker(out, cv::Point(p.x / 16, p.y / 16), kRejected, cv::MARKER_TILTED_CROSS,
                   static_cast<int>(6 * scale), 1, cv::LINE_AA);
    cv::putText(out, r.reason, cv::Point(p.x / 16 + 6, p.y / 16 + 4), cv::FONT_HERSHEY_PLAIN, 0.8,
                kRejected, 1, cv::LINE_AA);
  }
  return out;
}

}  // namespace zenith::detect
