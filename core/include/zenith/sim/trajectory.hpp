// Robot trajectories for simulated sequences: poses on the floor at a constant speed and
// frame rate, heading along the direction of travel.
#pragma once

#include <string>
#include <vector>

#include "zenith/landmark/landmark_map.hpp"

namespace zenith::sim {

struct TrajectoryPose {
  double time_s = 0.0;
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

struct LoopOptions {
  double center_x_m = 0.0, center_y_m = 0.0;
  double size_x_m = 4.0, size_y_m = 2.0;  // outer extent of the loop
  double corner_radius_m = 0.5;           // rounded rectangle; half the smaller size = stadium
  double speed_mps = 0.5;
  double frame_rate_hz = 30.0;
  int laps = 1;
};
// Counter-clockwise rounded rectangle, starting mid-way along the bottom edge.
std::vector<TrajectoryPose> LoopTrajectory(const LoopOptions& options);

struct LawnmowerOptions {
  double x0_m = 0.0, y0_m = 0.0, x1_m = 30.0, y1_m = 10.0;  // area covered
  double lane_spacing_m = 1.0;  // turns are half circles of half this radius
  double speed_mps = 1.0;
  double frame_rate_hz = 10.0;
};
// Lanes along x, from (x0, y0) upwards in y, turning at the ends.
std::vector<TrajectoryPose> LawnmowerTrajectory(const LawnmowerOptions& options);

// The robot standing at each waypoint (x, y, yaw; time ignored) for `dwell_s`, then at the
// next: poses whose truth stays put long enough to check a sensor's output against it.
// Throws InputError for no waypoints or a dwell under one frame.
std::vector<TrajectoryPose> WaypointTrajectory(const std::vector<TrajectoryPose>& waypoints,
                                               double dwell_s, double frame_rate_hz);
// "x y yaw_deg; x y yaw_deg; ..." (metres, degrees). Throws InputError naming the entry.
std::vector<TrajectoryPose> ParseWaypoints(const std::string& text);

// A loop around, and a lawnmower over, the landmarks of a map (its bounding box, at
// least 0.5 m a side). Throws InputError when the map has no landmarks.
LoopOptions LoopOverMap(const LandmarkMap& map);
LawnmowerOptions LawnmowerOverMap(const LandmarkMap& map);

}  // namespace zenith::sim
