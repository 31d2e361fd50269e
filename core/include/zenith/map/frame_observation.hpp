// One frame's decoded landmarks, as the map builder takes them (from images, or from
// robots' observation messages).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "zenith/detect/detection.hpp"

namespace zenith::map {

struct FrameObservation {
  std::int64_t time_ns = 0;
  std::string source;  // image name, for reports
  std::vector<detect::Detection> landmarks;
  std::size_t rig = 0;  // index of the camera rig that took the frame (BuildMap's `rigs`)
};

}  // namespace zenith::map
