// What the web monitor shows, in memory that does not grow with time: the map, every
// robot's latest pose with its covariance, a trail, its rate and its error against the
// ground truth (simulated cameras), every component's status, and the latest debug
// overlay of each robot. Fed from any thread (FleetSubscriptions); read by the pages as
// JSON: a snapshot for a page that connects, then the changes since the last TakeChanges.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "zenith/landmark/landmark_map.hpp"

namespace zenith::web {

struct RobotPose {
  std::int64_t stamp_ns = 0;  // the frame's time
  double x_m = 0, y_m = 0, yaw_rad = 0;
  std::array<double, 9> covariance{};  // row-major over x, y, yaw
  std::uint32_t map_version = 0;
  int landmarks_used = 0;
};

struct ComponentStatus {
  std::string node;         // /<ns>/<component>, as on rt/diagnostics
  std::string hardware_id;  // its container
  int level = 0;            // diagnostic_msgs: 0 OK, 1 WARN, 2 ERROR, 3 STALE
  std::string summary;
  std::vector<std::pair<std::string, std::string>> values;
};

struct FleetViewOptions {
  int trail_points = 600;        // per robot, one every trail_period_s at most
  double trail_period_s = 0.05;  // 30 s of trail
  double stale_after_s = 3.0;    // a robot without a pose this long is drawn stale
  std::size_t max_robots = 256;  // namespaces beyond this are counted, not shown
};

class FleetView {
 public:
  explicit FleetView(FleetViewOptions options = {});

  // received_ns: when the pose arrived (CLOCK_REALTIME), for the rate and the latency.
  void AddPose(const std::string& ns, const RobotPose& pose, std::int64_t received_ns);
  void AddTruth(const std::string& ns, const RobotPose& truth);
  void SetMap(const LandmarkMap& map, const std::string& map_id, std::uint32_t version);
  void SetComponent(const ComponentStatus& status);
  // The latest overlay of a robot, as the JPEG its localizer sent (served as it is).
  void SetImageJpeg(const std::string& ns, std::string jpeg, std::int64_t stamp_ns);

  // Everything, for a page that connects: {"type": "snapshot", ...}.
  std::string SnapshotJson(std::int64_t now_ns) const;
  // What changed since the last call, as events (JSON objects, one line each): "poses"
  // (the latest pose of each robot that moved), "map", "components", "images". Empty when
  // nothing changed.
  std::vector<std::string> TakeChanges(std::int64_t now_ns);
  // The latest overlay of `ns` as JPEG with its sequence number; nullopt when none came.
  std::optional<std::pair<std::uint64_t, std::string>> ImageJpeg(const std::string& ns) const;

  struct Counters {
    std::uint64_t poses = 0, truths = 0, maps = 0, images = 0, robots_refused = 0;
  };
  Counters counters() const;
  std::size_t robot_count() const;

 private:
  struct TrailPoint {
    double x_m, y_m;
  };
  struct Robot {
    RobotPose pose;
    bool has_pose = false, moved = false;
    std::int64_t received_ns = 0, last_trail_ns = 0;
    std::deque<TrailPoint> trail;
    // Rate over whole seconds: poses counted since window_start_ns.
    std::int64_t window_start_ns = 0;
    int window_poses = 0;
    double rate_hz = 0;
    // Ground truth by stamp, awaiting its pose (and poses awaiting their truth).
    std::map<std::int64_t, RobotPose> truths, poses_waiting;
    std::optional<double> error_m;
    std::uint64_t matched = 0;
    // The overlay.
    std::string jpeg;
    std::int64_t image_stamp_ns = 0;
    std::uint64_t image_seq = 0;
    bool image_changed = false;
  };
  Robot* RobotOf(const std::string& ns);  // nullptr past max_robots
  void Match(Robot& r);
  std::string RobotJson(const std::string& ns, const Robot& r, std::int64_t now_ns,
                        bool with_trail) const;
  std::string MapJson() const;
  std::string ComponentsJson() const;

  FleetViewOptions options_;
  mutable std::mutex mutex_;
  std::map<std::string, Robot> robots_;
  LandmarkMap map_;
  std::string map_id_;
  std::uint32_t map_version_ = 0;
  bool has_map_ = false, map_changed_ = false;
  std::map<std::string, ComponentStatus> components_;
  bool components_changed_ = false;
  Counters counters_;
};

}  // namespace zenith::web
