// Simulated ceilings: landmarks from a map, and the lamps that share the ceiling with them.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "zenith/camera_model/camera_model.hpp"
#include "zenith/landmark/landmark_map.hpp"

namespace zenith::sim {

struct CeilingLamp {
  enum class Shape { kTube, kDownlight };
  Shape shape = Shape::kTube;
  Eigen::Vector3d center_world_m = Eigen::Vector3d::Zero();  // on the ceiling
  double yaw_rad = 0.0;
  double length_m = 1.2;     // tube length
  double width_m = 0.06;     // tube width
  double diameter_m = 0.18;  // downlight diameter
  // Brightness in 8-bit DN before exposure; lamps in IR usually saturate (> 255).
  double level_dn = 400.0;
};

struct Scene {
  LandmarkMap map;
  std::vector<CeilingLamp> lamps;
};

// A warehouse-like ceiling: landmarks on a regular grid over [0, size_x] x [0, size_y],
// heights uniform in [z_min, z_max], yaw uniform, IDs from SelectIds(n, 2), the first
// one the reference; a fluorescent tube between every pair of landmark rows and a
// downlight in every other gap. Deterministic for a given seed.
struct GridSceneOptions {
  double size_x_m = 6.0;
  double size_y_m = 4.0;
  double spacing_m = 1.0;
  double spacing_y_m = 0.0;  // 0: same as spacing_m
  double z_min_m = 2.8;
  double z_max_m = 2.8;
  bool random_yaw = true;
  bool lamps = true;
  std::uint64_t seed = 1;
};
Scene MakeGridScene(const GridSceneOptions& options);

// The camera of a simulation that names none: 640x480, f = 400 px, no distortion (about
// 77 x 62 degrees).
CameraModel MakeDefaultSimCamera();

// Lamps for a map that came without any: a 0.6 m tube next to every landmark, 0.5 m along
// the map's x and 0.45 m along its y from it (beside it, not over it), 1 cm above.
void AddLampsBesideLandmarks(Scene* scene);

}  // namespace zenith::sim
