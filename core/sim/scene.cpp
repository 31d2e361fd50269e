#include "zenith/sim/scene.hpp"

#include <cmath>
#include <random>

namespace zenith::sim {

Scene MakeGridScene(const GridSceneOptions& o) {
  Scene scene;
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double spacing_y = o.spacing_y_m > 0 ? o.spacing_y_m : o.spacing_m;
  const int nx = std::max(1, static_cast<int>(std::floor(o.size_x_m / o.spacing_m + 1e-9)) + 1);
  const int ny = std::max(1, static_cast<int>(std::floor(o.size_y_m / spacing_y + 1e-9)) + 1);
  const std::vector<int> ids = SelectIds(nx * ny, 2, 2);
  std::size_t next = 0;
  for (int j = 0; j < ny && next < ids.size(); ++j) {
    for (int i = 0; i < nx && next < ids.size(); ++i) {
      MapLandmark l;
      l.id = ids[next++];
      l.x_m = i * o.spacing_m;
      l.y_m = j * spacing_y;
      l.z_m = o.z_min_m + (o.z_max_m - o.z_min_m) * unit(rng);
      l.yaw_rad = o.random_yaw ? (unit(rng) * 2 - 1) * M_PI : 0.0;
      scene.map.landmarks.push_back(l);
    }
  }
  if (!scene.map.landmarks.empty()) scene.map.reference_id = scene.map.landmarks.front().id;
  if (o.lamps) {
    for (int j = 0; j + 1 < ny; ++j) {
      for (int i = 0; i + 1 < nx; ++i) {
        CeilingLamp lamp;
        lamp.center_world_m = {(i + 0.5) * o.spacing_m, (j + 0.5) * spacing_y, o.z_max_m + 0.02};
        if ((i + j) % 2 == 0) {
          lamp.shape = CeilingLamp::Shape::kTube;
          lamp.length_m = std::min(1.2, 0.6 * o.spacing_m);
          lamp.yaw_rad = 0.0;
        } else {
          lamp.shape = CeilingLamp::Shape::kDownlight;
        }
        scene.lamps.push_back(lamp);
      }
    }
  }
  return scene;
}

CameraModel MakeDefaultSimCamera() { return MakeIdealCamera(640, 480, 400.0); }

void AddLampsBesideLandmarks(Scene* scene) {
  for (const auto& l : scene->map.landmarks) {
    CeilingLamp lamp;
    lamp.shape = CeilingLamp::Shape::kTube;
    lamp.center_world_m = {l.x_m + 0.5, l.y_m + 0.45, l.z_m + 0.01};
    lamp.yaw_rad = 0.0;
    lamp.length_m = 0.6;
    scene->lamps.push_back(lamp);
  }
}

}  // namespace zenith::sim
