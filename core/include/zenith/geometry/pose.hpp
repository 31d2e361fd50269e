// Rigid transforms. T_a_b maps points from frame b to frame a: x_a = T_a_b * x_b.
#pragma once

#include <Eigen/Geometry>

namespace zenith {

// Rotation R = Rz(yaw) * Ry(pitch) * Rx(roll) (REP-103 fixed-axis roll, pitch, yaw).
Eigen::Matrix3d RotationFromRollPitchYaw(double roll_rad, double pitch_rad, double yaw_rad);

// Inverse of RotationFromRollPitchYaw, with pitch in [-pi/2, pi/2].
Eigen::Vector3d RollPitchYawFromRotation(const Eigen::Matrix3d& R);

Eigen::Isometry3d MakeTransform(double x_m, double y_m, double z_m, double roll_rad,
                                double pitch_rad, double yaw_rad);

// Wraps an angle to (-pi, pi].
double WrapAngle(double angle_rad);

}  // namespace zenith
