#include "zenith/stargazer/records.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace zenith::stargazer {

namespace {

constexpr double kPi = 3.14159265358979323846;

double WrapRadians(double a) { return std::atan2(std::sin(a), std::cos(a)); }

}  // namespace

double WrapDegrees(double angle_deg) {
  double a = std::fmod(angle_deg, 360.0);
  if (a <= -180.0) a += 360.0;
  if (a > 180.0) a -= 360.0;
  return a;
}

SensorPose SensorPoseOf(const Eigen::Isometry3d& T_world_camera) {
  const Eigen::Vector3d x_axis_world = T_world_camera.linear().col(0);
  const Eigen::Vector3d origin = T_world_camera.translation();
  return {origin.x(), origin.y(), origin.z(), std::atan2(x_axis_world.y(), x_axis_world.x())};
}

std::vector<Record> MakeRecords(const LandmarkMap& map, const Eigen::Isometry3d& T_world_camera,
                                const std::vector<int>& seen_ids, const RecordOptions& options) {
  const SensorPose sensor = SensorPoseOf(T_world_camera);
  const Eigen::Isometry3d T_camera_world = T_world_camera.inverse();
  // The landmarks seen, by their angle off the optical axis.
  std::vector<std::pair<double, const MapLandmark*>> seen;
  for (const int id : seen_ids) {
    const MapLandmark* landmark = map.Find(id);
    if (!landmark) continue;
    const Eigen::Vector3d p_camera =
        T_camera_world * Eigen::Vector3d(landmark->x_m, landmark->y_m, landmark->z_m);
    seen.emplace_back(std::atan2(p_camera.head<2>().norm(), p_camera.z()), landmark);
  }
  std::sort(seen.begin(), seen.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  if (seen.size() > options.max_records) seen.resize(options.max_records);

  const MapLandmark* reference = options.reference_id ? map.Find(*options.reference_id) : nullptr;
  std::vector<Record> records;
  for (const auto& [off_axis_rad, landmark] : seen) {
    // F: the record's landmark (Alone), the RefID landmark or W (Map).
    double x_f = 0.0, y_f = 0.0, yaw_f = 0.0;
    if (!options.reference_id) {
      x_f = landmark->x_m, y_f = landmark->y_m, yaw_f = landmark->yaw_rad;
    } else if (reference) {
      x_f = reference->x_m, y_f = reference->y_m, yaw_f = reference->yaw_rad;
    }
    const double c = std::cos(-yaw_f), s = std::sin(-yaw_f);
    const double dx_world = sensor.x_m - x_f, dy_world = sensor.y_m - y_f;
    Record r;
    r.id = landmark->id;
    r.x_cm = 100.0 * (c * dx_world - s * dy_world);
    r.y_cm = 100.0 * (s * dx_world + c * dy_world);
    const double theta_rad = WrapRadians(sensor.yaw_rad - yaw_f);
    r.angle_deg = WrapDegrees(options.angle_sign * theta_rad * 180.0 / kPi);
    r.z_cm =
        options.fixed_height_cm ? *options.fixed_height_cm : 100.0 * (landmark->z_m - sensor.z_m);
    records.push_back(r);
  }
  return records;
}

std::vector<int> MapBuildingOrder(const LandmarkMap& map, int first_id) {
  std::vector<const MapLandmark*> left;
  for (const auto& l : map.landmarks) left.push_back(&l);
  if (left.empty()) return {};
  auto first = std::find_if(left.begin(), left.end(), [&](auto* l) { return l->id == first_id; });
  if (first == left.end() && map.reference_id)
    first =
        std::find_if(left.begin(), left.end(), [&](auto* l) { return l->id == *map.reference_id; });
  if (first == left.end()) first = left.begin();
  std::vector<int> order{(*first)->id};
  const MapLandmark* last = *first;
  left.erase(first);
  while (!left.empty()) {
    auto nearest = left.begin();
    double best = std::numeric_limits<double>::infinity();
    for (auto it = left.begin(); it != left.end(); ++it) {
      const double d = std::hypot((*it)->x_m - last->x_m, (*it)->y_m - last->y_m);
      if (d < best) best = d, nearest = it;
    }
    last = *nearest;
    order.push_back(last->id);
    left.erase(nearest);
  }
  return order;
}

}  // namespace zenith::stargazer
