// The landmark map and its YAML file (FORMATS.md, "Landmark map YAML").
#pragma once

#include <Eigen/Geometry>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "zenith/landmark/landmark_type.hpp"

namespace zenith {

inline constexpr const char* kLandmarkMapFormat = "zenith-landmark-map/1";

struct MapLandmark {
  int id = 0;
  std::string type = "default";
  // Pose of the grid centre in the world frame W (LANDMARK.md, "Landmark pose in a map").
  double x_m = 0.0;
  double y_m = 0.0;
  double z_m = 0.0;  // height above the floor
  double yaw_rad = 0.0;
  double roll_rad = 0.0;   // 0 unless the ceiling slopes
  double pitch_rad = 0.0;  // 0 unless the ceiling slopes
  // Quality written by the mapper; absent in hand-made maps.
  std::optional<double> std_xy_m;
  std::optional<double> std_yaw_rad;
  std::optional<int> observations;

  Eigen::Isometry3d T_world_landmark() const;
};

struct LandmarkMap {
  std::string frame_id = "map";
  std::optional<int> reference_id;
  std::map<std::string, LandmarkType> landmark_types{{"default", LandmarkType{}}};
  std::vector<MapLandmark> landmarks;

  const MapLandmark* Find(int id) const;
  const LandmarkType* FindType(const std::string& name) const;
  // Checks unique valid IDs, known types, valid types, finite values and that the
  // reference landmark exists. `why` names the offending landmark or type.
  bool IsValid(std::string* why) const;
};

// Reads and validates a map. Throws InputError naming the file, the line and the key.
LandmarkMap LoadLandmarkMap(const std::string& path);
LandmarkMap ParseLandmarkMap(const std::string& yaml_text, const std::string& source_name);

// The YAML text of a map; ParseLandmarkMap(SerializeLandmarkMap(m)) == m exactly.
std::string SerializeLandmarkMap(const LandmarkMap& map);

// Writes the map atomically (see WriteFileAtomic). Throws InputError on failure.
void SaveLandmarkMap(const LandmarkMap& map, const std::string& path);

// As SaveLandmarkMap, but an existing file at `path` is first kept (atomically) as
// `path` + ".bak", replacing an older backup. Returns whether a backup was made.
bool SaveLandmarkMapKeepingBackup(const LandmarkMap& map, const std::string& path);

}  // namespace zenith
