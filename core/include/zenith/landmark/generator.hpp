// Printable landmarks at exact physical scale: SVG, PDF and PNG (with its DPI recorded).
//
// The drawing shows the face the camera sees (never mirrored): cell (x, y) at column x
// from the left, row y from the top. Outside the grid: the ID and type, an arrow along
// the landmark's +X axis and one along +Y, and a thin cutting frame.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "zenith/landmark/landmark_type.hpp"

namespace zenith {

struct Drawing {
  struct Circle {
    double cx_m, cy_m, r_m;
  };
  struct Text {
    double x_m, y_m, size_m;
    std::string text;
  };
  struct Line {
    double x0_m, y0_m, x1_m, y1_m, width_m;
  };
  double width_m = 0.0;  // page or label size; origin top-left, y down
  double height_m = 0.0;
  std::vector<Circle> circles;  // filled black
  std::vector<Text> texts;
  std::vector<Line> lines;
};

// One landmark on a label just large enough for it and its marks.
Drawing DrawLandmark(int id, const LandmarkType& type, const std::string& type_name);

enum class Paper { kA4, kLetter };
// Many landmarks laid out on pages of the given paper; one Drawing per page. Throws
// InputError when a single landmark does not fit on the paper.
std::vector<Drawing> DrawSheets(const std::vector<int>& ids, const LandmarkType& type,
                                const std::string& type_name, Paper paper);

std::string DrawingToSvg(const Drawing& drawing);
std::string DrawingsToPdf(const std::vector<Drawing>& pages);
// Rasterised at `dpi`, anti-aliased, white background, 8-bit grey.
cv::Mat DrawingToImage(const Drawing& drawing, double dpi);
// PNG bytes with a pHYs chunk so printers use the right scale.
std::string EncodePngWithDpi(const cv::Mat& image, double dpi);

}  // namespace zenith
