// The robot file (FORMATS.md, "Robot file YAML"): where the camera sits on the robot.
#pragma once

#include <Eigen/Geometry>
#include <string>

namespace zenith {

struct RobotConfig {
  std::string frame_id = "base_link";
  // T_base_camera: camera optical frame in the robot base frame. Identity rotation means
  // camera x = robot x (forward), camera y = robot y (left), optical axis up.
  Eigen::Isometry3d T_base_camera = Eigen::Isometry3d::Identity();
};

RobotConfig LoadRobotConfig(const std::string& path);
// The robot file at `path`, or, for an empty path, the camera at the base origin (the
// default of components' `robot` parameters).
RobotConfig LoadRobotConfigOrDefault(const std::string& path);
RobotConfig ParseRobotConfig(const std::string& yaml_text, const std::string& source_name);
std::string SerializeRobotConfig(const RobotConfig& robot);

// Pose of the robot base on the floor, tilted by roll and pitch (uneven floor).
Eigen::Isometry3d MakeBasePose(double x_m, double y_m, double yaw_rad, double roll_rad = 0.0,
                               double pitch_rad = 0.0);

}  // namespace zenith
