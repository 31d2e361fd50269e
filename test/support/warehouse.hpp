// A simulated warehouse for mapping at scale, without rendering: a square ceiling with a
// landmark every 2.5 m (heights 2.8-3.2 m, random yaws), driven over in lanes 1.25 m apart
// by a robot whose camera (640x480, f = 400 px, 0.3 m above the floor) sees 2-4
// landmarks at a time. Observations are the projected dots with 0.03 px noise (what the
// detector delivers on a clean frame).
//
// Scale 1 is 100 landmarks (22.5 m a side) in 2,000 frames; scale s has s times both
// (side 22.5 * sqrt(s) m, rounded to the grid): 4 -> 400 landmarks, 16 -> 1,600 landmarks
// in 32,000 frames, a 100 m x 100 m site.
#pragma once

#include <vector>

#include "zenith/camera_model/camera_model.hpp"
#include "zenith/geometry/robot_config.hpp"
#include "zenith/map/frame_observation.hpp"
#include "zenith/sim/scene.hpp"

namespace zenith::test {

struct Warehouse {
  sim::Scene scene;  // the truth: scene.map, its reference the landmark at the origin
  std::vector<map::FrameObservation> frames;
  CameraModel camera = MakeIdealCamera(640, 480, 400.0);
  RobotConfig robot;
};

Warehouse MakeWarehouse(int scale);

}  // namespace zenith::test
