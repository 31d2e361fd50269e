#include "zenith/camera/simulated_camera.hpp"

#include <chrono>

#include "zenith/io/error.hpp"

namespace zenith::camera {

SimulatedCamera::SimulatedCamera(SimulatedCameraOptions options) : options_(std::move(options)) {
  std::string why;
  if (!options_.camera.IsValid(&why)) throw InputError("simulated camera: " + why);
  if (!options_.render.IsValid(&why)) throw InputError("simulated camera: " + why);
  if (options_.trajectory.empty()) throw InputError("simulated camera: empty trajectory");
}

std::optional<Frame> SimulatedCamera::Next() {
  const std::size_t n = options_.trajectory.size();
  if (!options_.repeat && sequence_ >= n) return std::nullopt;
  const std::uint64_t lap = sequence_ / n;
  const sim::TrajectoryPose& p = options_.trajectory[sequence_ % n];
  const double lap_s =
      options_.trajectory.back().time_s +
      (n > 1 ? options_.trajectory[1].time_s - options_.trajectory[0].time_s : 0.0);
  Frame frame;
  frame.sequence = sequence_;
  frame.origin = "simulated camera";
  const Eigen::Isometry3d T_world_base =
      MakeBasePose(p.x_m, p.y_m, p.yaw_rad, options_.roll_rad, options_.pitch_rad);
  sim::RenderOptions render = options_.render;
  render.seed = options_.render.seed + sequence_;
  frame.image = sim::Render(options_.scene, options_.camera,
                            T_world_base * options_.robot.T_base_camera, render)
                    .image;
  frame.T_world_base_truth = T_world_base;
  frame.device_time_ns = static_cast<std::int64_t>((p.time_s + lap * lap_s) * 1e9);
  frame.host_time_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                           std::chrono::system_clock::now().time_since_epoch())
                           .count();
  ++sequence_;
  return frame;
}

std::string SimulatedCamera::Describe() const {
  return "simulated camera " + std::to_string(options_.camera.width_px) + "x" +
         std::to_string(options_.camera.height_px) + ", " +
         std::to_string(options_.trajectory.size()) + " poses" +
         (options_.repeat ? " (repeating)" : "");
}

}  // namespace zenith::camera
