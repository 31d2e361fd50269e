// Zenith's pose as StarGazer records (STARGAZER_SERIAL.md, "Mapping Zenith's pose onto the
// fields"): the sensor frame S is the camera frame C reduced to the floor plane, and each
// record gives S in a reference frame F (the record's landmark, the map's RefID landmark,
// or W) in centimetres and degrees.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "zenith/landmark/landmark_map.hpp"
#include "zenith/stargazer/protocol.hpp"

namespace zenith::stargazer {

// The sensor on the floor plane: position and height of C's origin, yaw of C's +x axis
// about W's +z.
struct SensorPose {
  double x_m = 0.0, y_m = 0.0, z_m = 0.0, yaw_rad = 0.0;
};
SensorPose SensorPoseOf(const Eigen::Isometry3d& T_world_camera);

struct RecordOptions {
  // ANGLE = angle_sign * theta: -1 (the default) is the real sensor's clockwise count.
  double angle_sign = -1.0;
  // Reference frame: nullopt, each record's own landmark (Alone mode); otherwise the
  // landmark with this ID if the map has it, else W (Map mode, RefID).
  std::optional<int> reference_id;
  // HeightFix = Yes: Z is this height (cm) instead of the measured one.
  std::optional<double> fixed_height_cm;
  std::size_t max_records = 2;
};

// Records for the landmarks `seen_ids` (those of the map only), nearest the optical axis
// first, at most options.max_records.
std::vector<Record> MakeRecords(const LandmarkMap& map, const Eigen::Isometry3d& T_world_camera,
                                const std::vector<int>& seen_ids, const RecordOptions& options);

// The map's landmarks in the order map building names them: `first_id` (if the map has it,
// else the reference landmark, else the first), then each time the nearest landmark not
// yet named to the last one named.
std::vector<int> MapBuildingOrder(const LandmarkMap& map, int first_id);

// An angle in degrees wrapped into (-180, 180].
double WrapDegrees(double angle_deg);

}  // namespace zenith::stargazer
