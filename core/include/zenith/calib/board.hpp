// The calibration target and what a view of it is: the board's geometry, its points found
// in an image, and which views add something to a calibration.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace zenith::calib {

enum class Pattern { kChessboard, kSymmetricCircles, kAsymmetricCircles };

// "chessboard", "circles" (symmetric grid) or "acircles" (asymmetric grid), the names of
// the command line, the launch files and CalibrationRequest; nullopt for another.
std::optional<Pattern> ParsePattern(const std::string& name);
const char* ToString(Pattern pattern);
constexpr const char* kPatternNames = "chessboard, circles or acircles";

struct Board {
  Pattern pattern = Pattern::kChessboard;
  int rows = 6;             // inner corners (chessboard) or circles per column
  int cols = 9;             // inner corners (chessboard) or circles per row
  double square_m = 0.025;  // corner spacing; for asymmetric grids the circle spacing

  bool IsValid(std::string* why) const;
  // Target points (z = 0) in the order the detector reports them.
  std::vector<Eigen::Vector3d> ObjectPoints() const;
};

// The pattern's points in a grey image (chessboard corners refined to sub-pixel), or
// nullopt when the whole pattern is not found.
std::optional<std::vector<Eigen::Vector2d>> DetectPattern(const cv::Mat& grey, const Board& board);

struct View {
  std::string name;                       // image file, for reports
  std::vector<Eigen::Vector2d> image_px;  // one per Board::ObjectPoints() entry
};

// A view adds nothing when the board has not moved: every point within 2 % of the image
// diagonal of where it is in a view already taken. The index of that view, or nullopt
// when `image_px` is new.
std::optional<std::size_t> SameAsTakenView(const std::vector<Eigen::Vector2d>& image_px,
                                           const std::vector<View>& taken, int width_px,
                                           int height_px);

}  // namespace zenith::calib
