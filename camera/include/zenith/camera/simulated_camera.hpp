// A simulated ceiling camera: renders core's simulator along a trajectory, frame after
// frame, with the true robot pose on every frame. Used by the demo, the end-to-end tests
// and anyone trying Zenith without hardware.
#pragma once

#include <vector>

#include "zenith/camera/frame_source.hpp"
#include "zenith/geometry/robot_config.hpp"
#include "zenith/sim/renderer.hpp"
#include "zenith/sim/trajectory.hpp"

namespace zenith::camera {

struct SimulatedCameraOptions {
  sim::Scene scene;
  CameraModel camera;
  RobotConfig robot;
  std::vector<sim::TrajectoryPose> trajectory;
  sim::RenderOptions render;               // render.seed + frame number seeds each frame's noise
  double roll_rad = 0.0, pitch_rad = 0.0;  // floor tilt under the robot
  bool repeat = false;                     // start the trajectory again at its end
};

class SimulatedCamera final : public FrameSource {
 public:
  // Throws InputError when the camera or the render options are not valid, or the
  // trajectory is empty.
  explicit SimulatedCamera(SimulatedCameraOptions options);
  // Frames carry device_time_ns from the trajectory's clock (laps add up) and the true
  // T_world_base. nullopt at the end of the trajectory unless `repeat`.
  std::optional<Frame> Next() override;
  bool Ended() const override {
    return !options_.repeat && sequence_ >= options_.trajectory.size();
  }
  std::string Describe() const override;

 private:
  SimulatedCameraOptions options_;
  std::uint64_t sequence_ = 0;
};

}  // namespace zenith::camera
