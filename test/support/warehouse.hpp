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

#include <cstdint>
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

// `frames_per_landmark` frames in all (20: a frame every 0.22 m; 200: about a robot at
// 0.7 m/s filmed at 30 Hz); `seed` draws the dots' noise.
Warehouse MakeWarehouse(int scale, int frames_per_landmark = 20, std::uint64_t seed = 1);

// The truth in a built map's world: the reference landmark's frame on the floor.
LandmarkMap TruthInReferenceFrame(const LandmarkMap& truth);

// A built map against the truth (in the reference's frame), over the landmarks both hold
// but the reference. The map's pose is the reference landmark's, which its own dots
// measure to a millimetre and a fraction of a milliradian; that turn, times the distance,
// dominates the error far from it. The shape is what is left after the best rigid
// motion (turn and shift).
//
// How well the map's standard deviations cover the errors, over the landmarks with a
// std_xy_m: for a 2-D Gaussian error and std_xy = sqrt(var_x + var_y), the mean of
// d^2 / std_xy^2 (NEES) is 1, and 98 % of errors lie within 2 std_xy.
struct MapError {
  int compared = 0;
  double xy_rms_m = 0, xy_max_m = 0, z_rms_m = 0, yaw_rms_rad = 0;
  double turn_rad = 0, shift_m = 0, shape_rms_m = 0, shape_max_m = 0;
  int with_std = 0;
  double nees = 0, within_2std = 0;  // over with_std landmarks
};
MapError CompareWithTruth(const LandmarkMap& truth, const LandmarkMap& built);

}  // namespace zenith::test
