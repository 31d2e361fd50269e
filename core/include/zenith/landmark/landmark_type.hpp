// Physical landmark types: pitch, dot size and handedness (LANDMARK.md, "Geometry").
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "zenith/landmark/codec.hpp"

namespace zenith {

struct LandmarkType {
  // Centre-to-centre distance of neighbouring cells. The default is the printed
  // retro-reflective sheet; LED boards use 0.08 m.
  double pitch_m = 0.05;
  // Diameter of one dot. Must be smaller than the pitch so dots do not touch.
  double dot_diameter_m = 0.02;
  // Boards built with the opposite handedness decode through Reflect().
  bool mirrored = false;

  bool IsValid(std::string* why) const;

  // Centre of cell c in the landmark frame L: ((x - 1.5) p, (y - 1.5) p, 0).
  Eigen::Vector3d CellCenter_L(Cell c) const {
    return {(c.x - 1.5) * pitch_m, (c.y - 1.5) * pitch_m, 0.0};
  }
};

// Types known without a map: "default" (printed sheet, 50 mm pitch, 20 mm dots) and
// "led08" (LED boards, 80 mm pitch, 10 mm LEDs). nullopt for any other name.
std::optional<LandmarkType> BuiltInLandmarkType(const std::string& name);

}  // namespace zenith
