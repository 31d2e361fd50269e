#include "zenith/sim/trajectory.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "zenith/io/error.hpp"

namespace zenith::sim {

namespace {

// Walks a dense polyline at constant arc-length steps; heading from the local tangent.
std::vector<TrajectoryPose> Resample(const std::vector<Eigen::Vector2d>& path, double speed_mps,
                                     double rate_hz) {
  std::vector<TrajectoryPose> poses;
  if (path.size() < 2 || !(speed_mps > 0) || !(rate_hz > 0)) return poses;
  const double step = speed_mps / rate_hz;
  double travelled = 0.0, next = 0.0;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Eigen::Vector2d d = path[i + 1] - path[i];
    const double length = d.norm();
    if (length <= 0.0) continue;
    while (next <= travelled + length) {
      const Eigen::Vector2d p = path[i] + d * ((next - travelled) / length);
      poses.push_back(
          {static_cast<double>(poses.size()) / rate_hz, p.x(), p.y(), std::atan2(d.y(), d.x())});
      next += step;
    }
    travelled += length;
  }
  return poses;
}

void AppendLine(std::vector<Eigen::Vector2d>& path, const Eigen::Vector2d& to, double resolution) {
  const Eigen::Vector2d from = path.back();
  const int n = std::max(1, static_cast<int>(std::ceil((to - from).norm() / resolution)));
  for (int i = 1; i <= n; ++i) path.push_back(from + (to - from) * (static_cast<double>(i) / n));
}

void AppendArc(std::vector<Eigen::Vector2d>& path, const Eigen::Vector2d& center, double radius,
               double from_rad, double sweep_rad, double resolution) {
  const int n = std::max(1, static_cast<int>(std::ceil(std::abs(sweep_rad) * radius / resolution)));
  for (int i = 1; i <= n; ++i) {
    const double a = from_rad + sweep_rad * i / n;
    path.push_back(center + radius * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
}

constexpr double kResolution_m = 0.002;

}  // namespace

std::vector<TrajectoryPose> LoopTrajectory(const LoopOptions& o) {
  const double r = std::clamp(o.corner_radius_m, 0.0, 0.5 * std::min(o.size_x_m, o.size_y_m));
  const double hx = 0.5 * o.size_x_m, hy = 0.5 * o.size_y_m;
  const Eigen::Vector2d c(o.center_x_m, o.center_y_m);
  std::vector<Eigen::Vector2d> path{c + Eigen::Vector2d(0, -hy)};
  for (int lap = 0; lap < std::max(1, o.laps); ++lap) {
    AppendLine(path, c + Eigen::Vector2d(hx - r, -hy), kResolution_m);
    AppendArc(path, c + Eigen::Vector2d(hx - r, -hy + r), r, -M_PI / 2, M_PI / 2, kResolution_m);
    AppendLine(path, c + Eigen::Vector2d(hx, hy - r), kResolution_m);
    AppendArc(path, c + Eigen::Vector2d(hx - r, hy - r), r, 0, M_PI / 2, kResolution_m);
    AppendLine(path, c + Eigen::Vector2d(-hx + r, hy), kResolution_m);
    AppendArc(path, c + Eigen::Vector2d(-hx + r, hy - r), r, M_PI / 2, M_PI / 2, kResolution_m);
    AppendLine(path, c + Eigen::Vector2d(-hx, -hy + r), kResolution_m);
    AppendArc(path, c + Eigen::Vector2d(-hx + r, -hy + r), r, M_PI, M_PI / 2, kResolution_m);
    AppendLine(path, c + Eigen::Vector2d(0, -hy), kResolution_m);
  }
  return Resample(path, o.speed_mps, o.frame_rate_hz);
}

std::vector<TrajectoryPose> LawnmowerTrajectory(const LawnmowerOptions& o) {
  const double spacing = std::max(o.lane_spacing_m, 1e-3), r = spacing / 2;
  const int lanes = std::max(1, static_cast<int>(std::floor((o.y1_m - o.y0_m) / spacing)) + 1);
  std::vector<Eigen::Vector2d> path{{o.x0_m, o.y0_m}};
  for (int lane = 0; lane < lanes; ++lane) {
    const double y = o.y0_m + lane * spacing;
    const bool forward = lane % 2 == 0;
    AppendLine(path, {forward ? o.x1_m : o.x0_m, y}, kResolution_m);
    if (lane + 1 == lanes) break;
    // Half circle to the next lane about a centre half a lane up, just past the end.
    const Eigen::Vector2d centre(forward ? o.x1_m : o.x0_m, y + r);
    AppendArc(path, centre, r, -M_PI / 2, forward ? M_PI : -M_PI, kResolution_m);
  }
  return Resample(path, o.speed_mps, o.frame_rate_hz);
}

namespace {
struct Box {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
};
Box LandmarkBox(const LandmarkMap& map) {
  if (map.landmarks.empty()) throw InputError("the map has no landmarks to drive under");
  Box b;
  for (const auto& l : map.landmarks) {
    b.x0 = std::min(b.x0, l.x_m), b.y0 = std::min(b.y0, l.y_m);
    b.x1 = std::max(b.x1, l.x_m), b.y1 = std::max(b.y1, l.y_m);
  }
  return b;
}
}  // namespace

LoopOptions LoopOverMap(const LandmarkMap& map) {
  const Box b = LandmarkBox(map);
  LoopOptions loop;
  loop.center_x_m = (b.x0 + b.x1) / 2;
  loop.center_y_m = (b.y0 + b.y1) / 2;
  loop.size_x_m = std::max(0.5, b.x1 - b.x0);
  loop.size_y_m = std::max(0.5, b.y1 - b.y0);
  return loop;
}

LawnmowerOptions LawnmowerOverMap(const LandmarkMap& map) {
  const Box b = LandmarkBox(map);
  LawnmowerOptions mower;
  mower.x0_m = b.x0, mower.y0_m = b.y0;
  mower.x1_m = std::max(b.x1, b.x0 + 0.5), mower.y1_m = std::max(b.y1, b.y0 + 0.5);
  return mower;
}

std::vector<TrajectoryPose> WaypointTrajectory(const std::vector<TrajectoryPose>& waypoints,
                                               double dwell_s, double frame_rate_hz) {
  if (waypoints.empty()) throw InputError("waypoint trajectory: no waypoints");
  if (!(frame_rate_hz > 0) || !(dwell_s * frame_rate_hz >= 1.0))
    throw InputError("waypoint trajectory: the dwell must last at least one frame");
  const int frames_each = static_cast<int>(std::lround(dwell_s * frame_rate_hz));
  std::vector<TrajectoryPose> poses;
  for (const auto& w : waypoints) {
    for (int i = 0; i < frames_each; ++i) {
      TrajectoryPose p = w;
      p.time_s = static_cast<double>(poses.size()) / frame_rate_hz;
      poses.push_back(p);
    }
  }
  return poses;
}

std::vector<TrajectoryPose> ParseWaypoints(const std::string& text) {
  std::vector<TrajectoryPose> waypoints;
  std::stringstream entries(text);
  for (std::string entry; std::getline(entries, entry, ';');) {
    if (entry.find_first_not_of(" \t") == std::string::npos) continue;
    std::istringstream fields(entry);
    TrajectoryPose p;
    double yaw_deg = 0;
    std::string extra;
    if (!(fields >> p.x_m >> p.y_m >> yaw_deg) || (fields >> extra) || !std::isfinite(p.x_m) ||
        !std::isfinite(p.y_m) || !std::isfinite(yaw_deg))
      throw InputError("waypoint '" + entry + "': expected x y yaw_deg (metres, degrees)");
    p.yaw_rad = yaw_deg * M_PI / 180.0;
    waypoints.push_back(p);
  }
  if (waypoints.empty())
    throw InputError("waypoints: expected 'x y yaw_deg; ...', got '" + text + "'");
  return waypoints;
}

}  // namespace zenith::sim
