// What the LocalizerComponent hands to components in its container for every frame it
// processes (channel parameter `results_channel`, default "localization"): the frame's
// time, the pose if it located, and the map it located on. The StarGazer emulator reads it.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>

#include "zenith/landmark/landmark_map.hpp"
#include "zenith/localize/localizer.hpp"

namespace zenith::components {

struct LocalizationOutput {
  std::int64_t frame_time_ns = 0;  // the camera frame's host time
  std::optional<localize::RobotPose> pose;
  std::shared_ptr<const LandmarkMap> map;  // null: no map yet
};

}  // namespace zenith::components
