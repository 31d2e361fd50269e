// Named scenarios: what real ceilings, lenses and cameras add to a clean simulated
// frame, each a ceiling, a camera and a deterministic sequence of frames to render.
//
// They widen what the detector is tested against beyond the level, clean, distortion-free
// view: smooth glows, wide-angle lenses (strong barrel distortion, the rational model,
// fields of view past 100 degrees), the illuminator's fall-off, dim LED boards, JPEG,
// motion blur, lamps, sunlight and specks. The ceiling carries landmarks with random IDs
// (not Hamming-separated, as installations often are) on a 1 m grid, so every frame has
// landmarks all over the image, corners included.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "zenith/camera_model/camera_model.hpp"
#include "zenith/geometry/robot_config.hpp"
#include "zenith/sim/renderer.hpp"
#include "zenith/sim/scene.hpp"

namespace zenith::sim {

struct ScenarioFrame {
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  RenderOptions render;  // per frame: seed, glows, LED level, motion
};

struct Scenario {
  std::string name;
  std::string description;
  Scene scene;
  CameraModel camera;
  RobotConfig robot;  // the camera's mount: 0.3 m above the floor, looking up
  std::vector<ScenarioFrame> frames;
};

// Every scenario's name, in a stable order.
const std::vector<std::string>& ScenarioNames();
// One line on what the scenario models; throws InputError for an unknown name.
std::string ScenarioDescription(const std::string& name);
// `frame_count` frames of the scenario; the same name, count and seed give the same
// frames. Throws InputError for an unknown name (listing the known ones) or a count < 1.
Scenario MakeScenario(const std::string& name, int frame_count, std::uint64_t seed = 1);

}  // namespace zenith::sim
