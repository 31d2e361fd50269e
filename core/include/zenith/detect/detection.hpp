// What the detector finds: a decoded landmark in an image. The vocabulary of everything
// downstream (localization, mapping, messages), without the detector itself.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace zenith::detect {

struct DetectedDot {
  int cell = 0;                                         // bit index x + 4y
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();  // image pixels, as captured
};

struct Detection {
  int id = 0;
  std::string type;
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();  // grid centre, image pixels
  double yaw_image_rad = 0.0;                           // +X axis in the image, from +u towards +v
  double pitch_px = 0.0;
  double rms_cells = 0.0;         // dot residual from the grid, in pitches
  std::vector<DetectedDot> dots;  // every dot, in bit order
  // The dots' standard deviation per axis where it was measured (the localizer's
  // predicted search: from their spread about the prediction); 0: the localizer's own
  // dot_sigma_px. The localizer weighs the dots by it.
  double dot_sigma_px = 0.0;
};

}  // namespace zenith::detect
