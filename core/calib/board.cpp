#include "zenith/calib/board.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace zenith::calib {

std::optional<Pattern> ParsePattern(const std::string& name) {
  for (Pattern p : {Pattern::kChessboard, Pattern::kSymmetricCircles, Pattern::kAsymmetricCircles})
    if (name == ToString(p)) return p;
  return std::nullopt;
}

const char* ToString(Pattern pattern) {
  switch (pattern) {
    case Pattern::kChessboard:
      return "chessboard";
    case Pattern::kSymmetricCircles:
      return "circles";
    case Pattern::kAsymmetricCircles:
      return "acircles";
  }
  return "unknown";
}

bool Board::IsValid(std::string* why) const {
  auto fail = [why](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (rows < 2 || cols < 2) return fail("the board needs at least 2 rows and 2 columns");
  // Printed boards have tens of corners a side; a search for thousands pins a core.
  if (rows > 64 || cols > 64) return fail("the board may have at most 64 rows and 64 columns");
  if (pattern == Pattern::kChessboard && (rows < 3 || cols < 3)) {
    return fail("a chessboard needs at least 3 x 3 inner corners");
  }
  if (!(square_m > 0.0) || !std::isfinite(square_m) || square_m > 1.0)
    return fail("square size must be a positive number of metres, at most 1");
  return true;
}

std::vector<Eigen::Vector3d> Board::ObjectPoints() const {
  std::vector<Eigen::Vector3d> points;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      // OpenCV's asymmetric grid: every other row shifted by one spacing.
      const double x =
          pattern == Pattern::kAsymmetricCircles ? (2 * c + r % 2) * square_m : c * square_m;
      points.emplace_back(x, r * square_m, 0.0);
    }
  }
  return points;
}

std::optional<std::vector<Eigen::Vector2d>> DetectPattern(const cv::Mat& grey, const Board& board) {
  if (grey.empty() || grey.type() != CV_8UC1) return std::nullopt;
  const cv::Size size(board.cols, board.rows);
  std::vector<cv::Point2f> found;
  bool ok = false;
  if (board.pattern == Pattern::kChessboard) {
    // FAST_CHECK: a frame without a board (most of a live session's) returns at once
    // instead of after the full search.
    ok = cv::findChessboardCorners(
        grey, size, found,
        cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK);
    if (ok) {
      cv::cornerSubPix(grey, found, cv::Size(11, 11), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 1e-4));
    }
  } else {
    ok = cv::findCirclesGrid(grey, size, found,
                             board.pattern == Pattern::kSymmetricCircles
                                 ? cv::CALIB_CB_SYMMETRIC_GRID
                                 : cv::CALIB_CB_ASYMMETRIC_GRID);
  }
  if (!ok || found.size() != static_cast<std::size_t>(board.rows * board.cols)) return std::nullopt;
  std::vector<Eigen::Vector2d> points;
  for (const auto& p : found) points.emplace_back(p.x, p.y);
  return points;
}

std::optional<std::size_t> SameAsTakenView(const std::vector<Eigen::Vector2d>& image_px,
                                           const std::vector<View>& taken, int width_px,
                                           int height_px) {
  const double min_move_px = 0.02 * std::hypot(width_px, height_px);
  for (std::size_t v = 0; v < taken.size(); ++v) {
    const auto& other = taken[v].image_px;
    if (other.size() != image_px.size()) continue;
    double largest_px = 0;
    for (std::size_t i = 0; i < image_px.size(); ++i)
      largest_px = std::max(largest_px, (image_px[i] - other[i]).norm());
    if (largest_px < min_move_px) return v;
  }
  return std::nullopt;
}

}  // namespace zenith::calib
