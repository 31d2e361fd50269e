// Rigid transforms. T_a_b maps points from frame b to frame a: x_a = T_a_b * x_b.
#pragma once

#include <Eigen/Geometry>
#include <array>

namespace zenith {

// Rotation R = Rz(yaw) * Ry(pitch) * Rx(roll) (REP-103 fixed-axis roll, pitch, yaw).
Eigen::Matrix3d RotationFromRollPitchYaw(double roll_rad, double pitch_rad, double yaw_rad);

// Inverse of RotationFromRollPitchYaw, with pitch in [-pi/2, pi/2].
Eigen::Vector3d RollPitchYawFromRotation(const Eigen::Matrix3d& R);

Eigen::Isometry3d MakeTransform(double x_m, double y_m, double z_m, double roll_rad,
                                double pitch_rad, double yaw_rad);

// A rigid transform as the optimisers hold it (a parameter block): the angle-axis rotation
// (3), then the translation (3).
constexpr int kPoseBlockSize = 6;
std::array<double, kPoseBlockSize> ToPoseBlock(const Eigen::Isometry3d& T);
Eigen::Isometry3d FromPoseBlock(const std::array<double, kPoseBlockSize>& block);

// Wraps an angle to (-pi, pi].
double WrapAngle(double angle_rad);

}  // namespace zenith
