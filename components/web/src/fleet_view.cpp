// The web monitor's model: bounded per robot, JSON for the pages.
#include "zenith/web/fleet_view.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace zenith::web {

namespace {

using Json = nlohmann::ordered_json;

constexpr std::int64_t kSecondNs = 1'000'000'000;
// A pose and its frame's truth arrive within milliseconds: whatever waits longer than this
// behind the newest is given up, and never more than kMaxWaiting wait.
constexpr std::int64_t kPartnerWindowNs = kSecondNs;
constexpr std::size_t kMaxWaiting = 256;

// Numbers that JSON can carry (NaN and infinities as null).
Json Number(double x) { return std::isfinite(x) ? Json(x) : Json(nullptr); }

// Rounded to a tenth of a millimetre: the pages draw, they do not compute.
double Metres(double x) { return std::round(x * 1e4) / 1e4; }

}  // namespace

FleetView::FleetView(FleetViewOptions options) : options_(options) {}

FleetView::Robot* FleetView::RobotOf(const std::string& ns) {
  auto it = robots_.find(ns);
  if (it != robots_.end()) return &it->second;
  if (robots_.size() >= options_.max_robots) {
    ++counters_.robots_refused;
    return nullptr;
  }
  return &robots_[ns];
}

void FleetView::AddPose(const std::string& ns, const RobotPose& pose, std::int64_t received_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  Robot* r = RobotOf(ns);
  if (!r) return;
  ++counters_.poses;
  r->pose = pose;
  r->has_pose = r->moved = true;
  r->received_ns = received_ns;
  if (r->window_start_ns == 0) r->window_start_ns = received_ns;
  ++r->window_poses;
  if (received_ns - r->window_start_ns >= kSecondNs) {
    r->rate_hz = r->window_poses * 1e9 / static_cast<double>(received_ns - r->window_start_ns);
    r->window_start_ns = received_ns;
    r->window_poses = 0;
  }
  if (received_ns - r->last_trail_ns >= static_cast<std::int64_t>(options_.trail_period_s * 1e9)) {
    r->trail.push_back({pose.x_m, pose.y_m});
    r->last_trail_ns = received_ns;
    while (r->trail.size() > static_cast<std::size_t>(options_.trail_points)) r->trail.pop_front();
  }
  r->poses_waiting[pose.stamp_ns] = pose;
  Match(*r);
}

void FleetView::AddTruth(const std::string& ns, const RobotPose& truth) {
  std::lock_guard<std::mutex> lock(mutex_);
  Robot* r = RobotOf(ns);
  if (!r) return;
  ++counters_.truths;
  r->truths[truth.stamp_ns] = truth;
  Match(*r);
}

void FleetView::Match(Robot& r) {
  for (auto it = r.poses_waiting.begin(); it != r.poses_waiting.end();) {
    const auto truth = r.truths.find(it->first);
    if (truth == r.truths.end()) {
      ++it;
      continue;
    }
    r.error_m = std::hypot(it->second.x_m - truth->second.x_m, it->second.y_m - truth->second.y_m);
    ++r.matched;
    r.truths.erase(truth);
    it = r.poses_waiting.erase(it);
  }
  const auto expire = [](std::map<std::int64_t, RobotPose>& waiting, std::int64_t newest) {
    while (!waiting.empty() &&
           (waiting.size() > kMaxWaiting || newest - waiting.begin()->first > kPartnerWindowNs))
      waiting.erase(waiting.begin());
  };
  std::int64_t newest = 0;
  if (!r.truths.empty()) newest = std::max(newest, r.truths.rbegin()->first);
  if (!r.poses_waiting.empty()) newest = std::max(newest, r.poses_waiting.rbegin()->first);
  expire(r.truths, newest);
  expire(r.poses_waiting, newest);
}

void FleetView::SetMap(const LandmarkMap& map, const std::string& map_id, std::uint32_t version) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++counters_.maps;
  map_ = map;
  map_id_ = map_id;
  map_version_ = version;
  has_map_ = map_changed_ = true;
}

void FleetView::SetComponent(const ComponentStatus& status) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto& kept = components_[status.node];
  const bool same = kept.level == status.level && kept.summary == status.summary &&
                    kept.values == status.values && kept.hardware_id == status.hardware_id;
  if (same && !kept.node.empty()) return;
  kept = status;
  components_changed_ = true;
}

void FleetView::SetImageJpeg(const std::string& ns, std::string jpeg, std::int64_t stamp_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  Robot* r = RobotOf(ns);
  if (!r || jpeg.empty()) return;
  ++counters_.images;
  r->jpeg = std::move(jpeg);
  r->image_stamp_ns = stamp_ns;
  ++r->image_seq;
  r->image_changed = true;
}

std::optional<std::pair<std::uint64_t, std::string>> FleetView::ImageJpeg(
    const std::string& ns) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = robots_.find(ns);
  if (it == robots_.end() || it->second.jpeg.empty()) return std::nullopt;
  return std::pair(it->second.image_seq, it->second.jpeg);
}

std::string FleetView::RobotJson(const std::string& ns, const Robot& r, std::int64_t now_ns,
                                 bool with_trail) const {
  const RobotPose& p = r.pose;
  const auto& c = p.covariance;
  Json j = {
      {"ns", ns},
      {"stamp_ns", p.stamp_ns},
      {"x_m", Metres(p.x_m)},
      {"y_m", Metres(p.y_m)},
      {"yaw_rad", Number(p.yaw_rad)},
      // The position block of the covariance (m^2) and the yaw variance (rad^2).
      {"cov_xy", {Number(c[0]), Number(c[1]), Number(c[4])}},
      {"var_yaw", Number(c[8])},
      {"map_version", p.map_version},
      {"landmarks_used", p.landmarks_used},
      {"rate_hz", Number(std::round(r.rate_hz * 10) / 10)},
      {"error_m", r.error_m ? Number(*r.error_m) : Json(nullptr)},
      {"stale", now_ns - r.received_ns > static_cast<std::int64_t>(options_.stale_after_s * 1e9)},
      {"image_stamp_ns", r.image_stamp_ns}};
  if (with_trail) {
    Json trail = Json::array();
    for (const TrailPoint& t : r.trail) trail.push_back({Metres(t.x_m), Metres(t.y_m)});
    j["trail"] = std::move(trail);
  }
  return j.dump();
}

std::string FleetView::MapJson() const {
  Json landmarks = Json::array();
  for (const MapLandmark& l : map_.landmarks) {
    landmarks.push_back({{"id", l.id},
                         {"x_m", Metres(l.x_m)},
                         {"y_m", Metres(l.y_m)},
                         {"z_m", Metres(l.z_m)},
                         {"yaw_rad", Number(l.yaw_rad)},
                         {"std_xy_m", l.std_xy_m ? Number(*l.std_xy_m) : Json(nullptr)},
                         {"observations", l.observations ? Json(*l.observations) : Json(nullptr)}});
  }
  return Json{{"map_id", map_id_}, {"version", map_version_}, {"landmarks", std::move(landmarks)}}
      .dump();
}

std::string FleetView::ComponentsJson() const {
  Json list = Json::array();
  for (const auto& [node, s] : components_) {
    Json values = Json::object();
    for (const auto& [key, value] : s.values) values[key] = value;
    // /<ns>/<component>: the last segment names the component, the rest its namespace.
    const std::size_t slash = node.rfind('/');
    const std::string ns =
        slash == std::string::npos || slash == 0 ? "" : node.substr(1, slash - 1);
    const std::string component = slash == std::string::npos ? node : node.substr(slash + 1);
    list.push_back({{"node", node},
                    {"ns", ns},
                    {"component", component},
                    {"container", s.hardware_id},
                    {"level", s.level},
                    {"summary", s.summary},
                    {"values", std::move(values)}});
  }
  return list.dump();
}

std::string FleetView::SnapshotJson(std::int64_t now_ns) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::string robots = "[";
  for (const auto& [ns, r] : robots_) {
    if (!r.has_pose) continue;
    if (robots.size() > 1) robots += ",";
    robots += RobotJson(ns, r, now_ns, true);
  }
  robots += "]";
  return "{\"type\":\"snapshot\",\"now_ns\":" + std::to_string(now_ns) +
         ",\"map\":" + (has_map_ ? MapJson() : "null") + ",\"robots\":" + robots +
         ",\"components\":" + ComponentsJson() + "}";
}

std::vector<std::string> FleetView::TakeChanges(std::int64_t now_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::string> events;
  std::string robots;
  for (auto& [ns, r] : robots_) {
    if (!r.moved) continue;
    r.moved = false;
    robots += (robots.empty() ? "" : ",") + RobotJson(ns, r, now_ns, false);
  }
  if (!robots.empty())
    events.push_back("{\"type\":\"poses\",\"now_ns\":" + std::to_string(now_ns) + ",\"robots\":[" +
                     robots + "]}");
  if (map_changed_) {
    map_changed_ = false;
    events.push_back("{\"type\":\"map\",\"map\":" + MapJson() + "}");
  }
  if (components_changed_) {
    components_changed_ = false;
    events.push_back("{\"type\":\"components\",\"components\":" + ComponentsJson() + "}");
  }
  std::string images;
  for (auto& [ns, r] : robots_) {
    if (!r.image_changed) continue;
    r.image_changed = false;
    images += (images.empty() ? "" : ",") + Json{{"ns", ns}, {"stamp_ns", r.image_stamp_ns}}.dump();
  }
  if (!images.empty()) events.push_back("{\"type\":\"images\",\"images\":[" + images + "]}");
  return events;
}

FleetView::Counters FleetView::counters() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counters_;
}

std::size_t FleetView::robot_count() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return robots_.size();
}

}  // namespace zenith::web
