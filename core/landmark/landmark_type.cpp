#include "zenith/landmark/landmark_type.hpp"

#include <cmath>

namespace zenith {

bool LandmarkType::IsValid(std::string* why) const {
  auto fail = [why](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  // Printed sheets have 50 mm, LED boards 80 mm: a pitch outside [2 mm, 0.5 m] is a typo.
  if (!std::isfinite(pitch_m) || pitch_m < 0.002 || pitch_m > 0.5)
    return fail("pitch_m must be between 0.002 and 0.5 metres");
  if (!std::isfinite(dot_diameter_m) || dot_diameter_m <= 0.0)
    return fail("dot_diameter_m must be a positive number of metres");
  if (dot_diameter_m >= pitch_m) return fail("dot_diameter_m must be smaller than pitch_m");
  return true;
}

std::optional<LandmarkType> BuiltInLandmarkType(const std::string& name) {
  if (name == "default") return LandmarkType{};
  if (name == "led08") return LandmarkType{0.08, 0.01, false};
  return std::nullopt;
}

}  // namespace zenith
