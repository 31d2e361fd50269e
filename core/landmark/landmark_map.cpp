#include "zenith/landmark/landmark_map.hpp"

#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

#include "io/yaml_util.hpp"
#include "zenith/geometry/pose.hpp"
#include "zenith/io/error.hpp"
#include "zenith/io/files.hpp"

namespace zenith {

Eigen::Isometry3d MapLandmark::T_world_landmark() const {
  return MakeTransform(x_m, y_m, z_m, roll_rad, pitch_rad, yaw_rad);
}

const MapLandmark* LandmarkMap::Find(int id) const {
  for (const auto& landmark : landmarks) {
    if (landmark.id == id) return &landmark;
  }
  return nullptr;
}

const LandmarkType* LandmarkMap::FindType(const std::string& name) const {
  const auto it = landmark_types.find(name);
  return it == landmark_types.end() ? nullptr : &it->second;
}

bool LandmarkMap::IsValid(std::string* why) const {
  auto fail = [why](const std::string& reason) {
    if (why) *why = reason;
    return false;
  };
  for (const auto& [name, type] : landmark_types) {
    std::string reason;
    if (name.empty() || name.size() > 64 ||
        name.find_first_not_of(
            "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.") !=
            std::string::npos)
      return fail("landmark type name '" + name.substr(0, 64) +
                  "': expected 1 to 64 letters, digits, '_', '-' or '.'");
    if (!type.IsValid(&reason)) return fail("landmark type '" + name + "': " + reason);
  }
  std::set<int> seen;
  for (const auto& l : landmarks) {
    const std::string which = "landmark " + std::to_string(l.id);
    if (!IsValidId(l.id)) return fail(which + ": not a valid landmark ID");
    if (!seen.insert(l.id).second) return fail(which + ": duplicate ID");
    if (!FindType(l.type)) return fail(which + ": unknown landmark type '" + l.type + "'");
    for (double v : {l.x_m, l.y_m, l.z_m, l.yaw_rad, l.roll_rad, l.pitch_rad}) {
      if (!std::isfinite(v)) return fail(which + ": non-finite pose value");
    }
    // A site is at most 10 km across and 1 km high.
    if (std::abs(l.x_m) > 1e4 || std::abs(l.y_m) > 1e4 || std::abs(l.z_m) > 1e3)
      return fail(which + ": position beyond 10 km (x, y) or 1 km (z) of the origin");
    if (l.std_xy_m && (!std::isfinite(*l.std_xy_m) || *l.std_xy_m < 0))
      return fail(which + ": std_xy_m must be a finite number >= 0");
    if (l.std_yaw_rad && (!std::isfinite(*l.std_yaw_rad) || *l.std_yaw_rad < 0))
      return fail(which + ": std_yaw_rad must be a finite number >= 0");
    if (l.observations && *l.observations < 0) return fail(which + ": observations must be >= 0");
  }
  if (reference_id && !Find(*reference_id)) {
    return fail("reference_id " + std::to_string(*reference_id) + " is not in the map");
  }
  return true;
}

namespace {

LandmarkType ParseType(const std::string& src, const YAML::Node& node, const std::string& name) {
  if (!node.IsMap()) yaml::Fail(src, node, "landmark_types." + name, "a mapping");
  LandmarkType type;
  type.pitch_m = yaml::RequiredDouble(src, node, "pitch_m");
  type.dot_diameter_m = yaml::RequiredDouble(src, node, "dot_diameter_m");
  if (node["mirrored"]) type.mirrored = yaml::ToBool(src, node["mirrored"], "mirrored");
  std::string why;
  if (!type.IsValid(&why)) {
    throw InputError(yaml::Where(src, node) + ": landmark type '" + name + "': " + why);
  }
  return type;
}

MapLandmark ParseLandmark(const std::string& src, const YAML::Node& node) {
  if (!node.IsMap()) yaml::Fail(src, node, "landmarks[]", "a mapping with id, type, x, y, z, yaw");
  MapLandmark l;
  const long long id = yaml::ToInteger(src, yaml::Required(src, node, "id"), "id");
  if (!IsValidId(static_cast<int>(id)) || id > 0xFFFF) {
    yaml::Fail(src, node["id"], "id", "a valid landmark ID (no corner bit, at least one data bit)");
  }
  l.id = static_cast<int>(id);
  if (node["type"]) l.type = yaml::ToString(src, node["type"], "type");
  l.x_m = yaml::RequiredDouble(src, node, "x");
  l.y_m = yaml::RequiredDouble(src, node, "y");
  l.z_m = yaml::RequiredDouble(src, node, "z");
  l.yaw_rad = yaml::RequiredDouble(src, node, "yaw");
  l.roll_rad = yaml::OptionalDouble(src, node, "roll", 0.0);
  l.pitch_rad = yaml::OptionalDouble(src, node, "pitch", 0.0);
  if (node["std_xy_m"]) l.std_xy_m = yaml::ToDouble(src, node["std_xy_m"], "std_xy_m");
  if (node["std_yaw_rad"]) l.std_yaw_rad = yaml::ToDouble(src, node["std_yaw_rad"], "std_yaw_rad");
  if (node["observations"]) {
    const long long n = yaml::ToInteger(src, node["observations"], "observations");
    if (n < 0) yaml::Fail(src, node["observations"], "observations", "a count >= 0");
    l.observations = static_cast<int>(n);
  }
  return l;
}

}  // namespace

LandmarkMap ParseLandmarkMap(const std::string& text, const std::string& src) {
  const YAML::Node root = yaml::Parse(src, text);
  if (!root.IsMap()) throw InputError(src + ": expected a landmark map (a YAML mapping)");
  const std::string format = yaml::ToString(src, yaml::Required(src, root, "format"), "format");
  if (format != kLandmarkMapFormat) {
    yaml::Fail(src, root["format"], "format", std::string("'") + kLandmarkMapFormat + "'");
  }
  LandmarkMap map;
  if (root["frame_id"]) map.frame_id = yaml::ToString(src, root["frame_id"], "frame_id");
  if (root["reference_id"]) {
    map.reference_id = static_cast<int>(yaml::ToInteger(src, root["reference_id"], "reference_id"));
  }
  if (const YAML::Node types = root["landmark_types"]) {
    if (!types.IsMap()) yaml::Fail(src, types, "landmark_types", "a mapping of type names");
    map.landmark_types.clear();
    for (const auto& entry : types) {
      const std::string name = yaml::KeyName(src, entry.first);
      map.landmark_types[name] = ParseType(src, entry.second, name);
    }
  }
  const YAML::Node landmarks = yaml::Required(src, root, "landmarks");
  if (!landmarks.IsSequence()) yaml::Fail(src, landmarks, "landmarks", "a list");
  std::set<int> seen;
  for (const auto& node : landmarks) {
    MapLandmark l = ParseLandmark(src, node);
    if (!seen.insert(l.id).second) {
      throw InputError(yaml::Where(src, node) + ": key 'id': duplicate landmark ID " +
                       std::to_string(l.id));
    }
    if (!map.FindType(l.type)) {
      throw InputError(yaml::Where(src, node) + ": key 'type': unknown landmark type '" + l.type +
                       "' (not in landmark_types)");
    }
    map.landmarks.push_back(std::move(l));
  }
  std::string why;
  if (!map.IsValid(&why)) throw InputError(src + ": " + why);
  return map;
}

LandmarkMap LoadLandmarkMap(const std::string& path) {
  return ParseLandmarkMap(ReadFile(path), path);
}

std::string SerializeLandmarkMap(const LandmarkMap& map) {
  std::ostringstream out;
  const auto num = [](double v) { return FormatDouble(v); };
  out << "format: " << kLandmarkMapFormat << "\n";
  out << "frame_id: " << map.frame_id << "\n";
  if (map.reference_id) out << "reference_id: " << *map.reference_id << "\n";
  out << "landmark_types:\n";
  for (const auto& [name, t] : map.landmark_types) {
    out << "  " << name << ": {pitch_m: " << num(t.pitch_m)
        << ", dot_diameter_m: " << num(t.dot_diameter_m)
        << ", mirrored: " << (t.mirrored ? "true" : "false") << "}\n";
  }
  out << "landmarks:" << (map.landmarks.empty() ? " []" : "") << "\n";
  for (const auto& l : map.landmarks) {
    out << "  - {id: " << l.id << ", type: " << l.type << ", x: " << num(l.x_m)
        << ", y: " << num(l.y_m) << ", z: " << num(l.z_m) << ", yaw: " << num(l.yaw_rad);
    if (l.roll_rad != 0.0) out << ", roll: " << num(l.roll_rad);
    if (l.pitch_rad != 0.0) out << ", pitch: " << num(l.pitch_rad);
    if (l.std_xy_m) out << ", std_xy_m: " << num(*l.std_xy_m);
    if (l.std_yaw_rad) out << ", std_yaw_rad: " << num(*l.std_yaw_rad);
    if (l.observations) out << ", observations: " << *l.observations;
    out << "}\n";
  }
  return out.str();
}

void SaveLandmarkMap(const LandmarkMap& map, const std::string& path) {
  std::string why;
  if (!map.IsValid(&why)) throw InputError(path + ": refusing to write an invalid map: " + why);
  WriteFileAtomic(path, SerializeLandmarkMap(map));
}

bool SaveLandmarkMapKeepingBackup(const LandmarkMap& map, const std::string& path) {
  std::string why;
  if (!map.IsValid(&why)) throw InputError(path + ": refusing to write an invalid map: " + why);
  std::error_code error;
  const bool had_old = std::filesystem::is_regular_file(path, error);
  if (had_old) WriteFileAtomic(path + ".bak", ReadFile(path));
  WriteFileAtomic(path, SerializeLandmarkMap(map));
  return had_old;
}

}  // namespace zenith
