#include "zenith/geometry/robot_config.hpp"

#include <sstream>

#include "io/yaml_util.hpp"
#include "zenith/geometry/pose.hpp"
#include "zenith/io/files.hpp"

namespace zenith {

RobotConfig ParseRobotConfig(const std::string& text, const std::string& src) {
  const YAML::Node root = yaml::Parse(src, text);
  if (!root.IsMap()) throw InputError(src + ": expected a robot file (a YAML mapping)");
  RobotConfig robot;
  if (root["frame_id"]) robot.frame_id = yaml::ToString(src, root["frame_id"], "frame_id");
  const YAML::Node mount = yaml::Required(src, root, "camera_mount");
  if (!mount.IsMap())
    yaml::Fail(src, mount, "camera_mount", "a mapping {x, y, z, roll, pitch, yaw}");
  const auto get = [&](const char* key) { return yaml::OptionalDouble(src, mount, key, 0.0); };
  robot.T_base_camera =
      MakeTransform(get("x"), get("y"), get("z"), get("roll"), get("pitch"), get("yaw"));
  return robot;
}

RobotConfig LoadRobotConfig(const std::string& path) {
  return ParseRobotConfig(ReadFile(path), path);
}

std::string SerializeRobotConfig(const RobotConfig& robot) {
  const Eigen::Vector3d t = robot.T_base_camera.translation();
  const Eigen::Vector3d rpy = RollPitchYawFromRotation(robot.T_base_camera.linear());
  std::ostringstream out;
  out << "frame_id: " << robot.frame_id << "\n"
      << "camera_mount: {x: " << FormatDouble(t.x()) << ", y: " << FormatDouble(t.y())
      << ", z: " << FormatDouble(t.z()) << ", roll: " << FormatDouble(rpy.x())
      << ", pitch: " << FormatDouble(rpy.y()) << ", yaw: " << FormatDouble(rpy.z()) << "}\n";
  return out.str();
}

Eigen::Isometry3d MakeBasePose(double x_m, double y_m, double yaw_rad, double roll_rad,
                               double pitch_rad) {
  return MakeTransform(x_m, y_m, 0.0, roll_rad, pitch_rad, yaw_rad);
}

RobotConfig LoadRobotConfigOrDefault(const std::string& path) {
  return path.empty() ? RobotConfig{} : LoadRobotConfig(path);
}

}  // namespace zenith
