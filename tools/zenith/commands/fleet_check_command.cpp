// zenith fleet check: joins the domain as a late joiner and checks, with a deadline, that
// every robot named localizes: enough poses matched to the simulator's truth, within an
// error bound, on the expected map version. For commissioning and for the container fleet
// test (test/docker/fleet_test.sh), which drives faults between checks.
#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include "commands.hpp"
#include "dds_cli.hpp"
#include "json.hpp"
#include "zenith/io/error.hpp"
#include "zenith/io/files.hpp"
#include "zenith/messages/messages.hpp"
#include "zenith/messages/topics.hpp"

namespace zenith::cli {

namespace {

using Clock = std::chrono::steady_clock;
using PoseSubscriber = dds::Subscriber<zenith_msgs_msg_dds__Pose_>;

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> out;
  std::string item;
  for (char c : text + ",") {
    if (c == ',' || c == ' ') {
      if (!item.empty()) out.push_back(item);
      item.clear();
    } else {
      item += c;
    }
  }
  return out;
}

struct Robot {
  std::string ns;
  std::unique_ptr<PoseSubscriber> poses, truths;
  // Awaiting their partners: truths, and poses with their map versions.
  std::map<std::int64_t, Eigen::Vector2d> truth_by_stamp;
  std::map<std::int64_t, std::pair<Eigen::Vector2d, std::uint32_t>> pose_by_stamp;
  std::vector<double> error_mm;  // of poses on the expected map version
  std::uint64_t poses_seen = 0;
  std::uint32_t map_version = 0;    // of the latest pose
  std::int64_t first_pose_ns = -1;  // stamp of the first pose on the expected version
  std::string problem;              // why it does not pass yet

  double Quantile(double q) const {
    if (error_mm.empty()) return NAN;
    std::vector<double> v = error_mm;
    const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * v.size()));
    std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
    return v[k];
  }
};

int RunFleetCheck(const ParsedArgs& args) {
  const std::vector<std::string> names = SplitList(args.Get("robots"));
  if (names.empty()) throw UsageError("--robots: expected a list of namespaces, got none");
  const double deadline_s = args.GetDouble("deadline-s", 60);
  const double max_error_mm = args.GetDouble("max-error-mm", 5);
  const long long min_poses = args.GetInt("poses", 30);
  std::optional<std::uint32_t> want_version;
  if (const auto v = args.GetOptional("map-version")) {
    want_version = static_cast<std::uint32_t>(ParseInt("--map-version", *v));
  }
  const bool same_version = args.Has("same-map-version");
  std::optional<std::int64_t> since_ns;
  if (const auto s = args.GetOptional("since-unix-ns")) since_ns = ParseInt("--since-unix-ns", *s);
  std::optional<double> first_within_s;
  if (const auto s = args.GetOptional("first-pose-within-s")) {
    first_within_s = ParseDouble("--first-pose-within-s", *s);
    if (!since_ns) throw UsageError("--first-pose-within-s needs --since-unix-ns");
  }

  const auto participant = ParticipantFromArgs(args);
  dds::Subscriber<zenith_msgs_msg_dds__LandmarkMap_> maps(
      *participant, dds::RosTopicName("", messages::topics::kMap), dds::QosProfile::kMap);
  std::vector<Robot> robots(names.size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    robots[i].ns = names[i];
    robots[i].poses = std::make_unique<PoseSubscriber>(
        *participant, dds::RosTopicName(names[i], messages::topics::kPose),
        dds::QosProfile::kState);
    robots[i].truths = std::make_unique<PoseSubscriber>(
        *participant, dds::RosTopicName(names[i], messages::topics::kGroundTruth),
        dds::QosProfile::kState);
  }
  std::cout << "fleet check: " << names.size() << " robots, deadline " << deadline_s << " s"
            << std::endl;

  std::uint32_t served_version = 0;
  std::size_t served_landmarks = 0;
  double map_after_s = NAN;
  const auto start = Clock::now();
  bool passed = false;
  while (!passed && Clock::now() - start < std::chrono::duration<double>(deadline_s)) {
    robots.front().poses->Wait(std::chrono::milliseconds(20));
    maps.TakeEach([&](const zenith_msgs_msg_dds__LandmarkMap_& m, const dds_sample_info_t&) {
      try {
        served_landmarks = messages::ParseMap(m).landmarks.size();
        served_version = m.version;
        if (std::isnan(map_after_s))
          map_after_s = std::chrono::duration<double>(Clock::now() - start).count();
      } catch (const InputError& e) {
        std::cerr << "fleet check: the served map: " << e.what() << "\n";
      }
    });
    const std::optional<std::uint32_t> expected =
        want_version
            ? want_version
            : (same_version && served_version ? std::optional(served_version) : std::nullopt);
    passed = true;
    for (Robot& r : robots) {
      const auto matched = [&](const Eigen::Vector2d& truth, const Eigen::Vector2d& pose,
                               std::uint32_t version, std::int64_t stamp) {
        if (expected && version != *expected) return;
        if (since_ns && stamp < *since_ns) return;
        r.error_mm.push_back(1e3 * (pose - truth).norm());
        if (r.first_pose_ns < 0) r.first_pose_ns = stamp;
      };
      r.truths->TakeEach(
          [&](const zenith_msgs_msg_dds__Pose_& m, const dds_sample_info_t&) {
            const std::int64_t stamp = messages::FromStamp(m.header.stamp);
            const Eigen::Vector2d truth(m.x, m.y);
            const auto it = r.pose_by_stamp.find(stamp);
            if (it == r.pose_by_stamp.end()) {
              r.truth_by_stamp[stamp] = truth;
              return;
            }
            matched(truth, it->second.first, it->second.second, stamp);
            r.pose_by_stamp.erase(it);
          },
          256);
      r.poses->TakeEach(
          [&](const zenith_msgs_msg_dds__Pose_& m, const dds_sample_info_t&) {
            const std::int64_t stamp = messages::FromStamp(m.header.stamp);
            ++r.poses_seen;
            r.map_version = m.map_version;
            const Eigen::Vector2d pose(m.x, m.y);
            const auto it = r.truth_by_stamp.find(stamp);
            if (it == r.truth_by_stamp.end()) {
              r.pose_by_stamp[stamp] = {pose, m.map_version};
              return;
            }
            matched(it->second, pose, m.map_version, stamp);
            r.truth_by_stamp.erase(it);
          },
          256);
      while (r.truth_by_stamp.size() > 1000) r.truth_by_stamp.erase(r.truth_by_stamp.begin());
      while (r.pose_by_stamp.size() > 1000) r.pose_by_stamp.erase(r.pose_by_stamp.begin());

      std::ostringstream why;
      if (static_cast<long long>(r.error_mm.size()) < min_poses) {
        why << r.error_mm.size() << " of " << min_poses << " poses matched to the truth";
        if (expected) why << " on map version " << *expected;
        why << " (" << r.poses_seen << " poses seen, latest on map version " << r.map_version
            << ")";
      } else if (!(r.Quantile(0.95) <= max_error_mm)) {
        why << "p95 error " << r.Quantile(0.95) << " mm > " << max_error_mm << " mm";
      } else if (first_within_s &&
                 static_cast<double>(r.first_pose_ns - *since_ns) * 1e-9 > *first_within_s) {
        why << "first pose " << static_cast<double>(r.first_pose_ns - *since_ns) * 1e-9
            << " s after the start, more than " << *first_within_s << " s";
      }
      r.problem = why.str();
      passed = passed && r.problem.empty();
    }
    passed = passed && served_version > 0;
  }

  const double elapsed_s = std::chrono::duration<double>(Clock::now() - start).count();
  std::cout << std::fixed << std::setprecision(2);
  std::cout << "map: "
            << (served_version ? "version " + std::to_string(served_version) + ", " +
                                     std::to_string(served_landmarks) + " landmarks"
                               : std::string("none received"));
  if (!std::isnan(map_after_s)) std::cout << ", received " << map_after_s << " s after joining";
  std::cout << "\n";
  json::Value robots_json = json::Value::array();
  for (std::size_t i = 0; i < robots.size(); ++i) {
    const Robot& r = robots[i];
    const double first_s = since_ns && r.first_pose_ns >= 0
                               ? static_cast<double>(r.first_pose_ns - *since_ns) * 1e-9
                               : NAN;
    std::cout << r.ns << ": " << (r.problem.empty() ? "ok" : "FAIL") << ", " << r.error_mm.size()
              << " poses matched, error p50 " << r.Quantile(0.5) << " mm p95 " << r.Quantile(0.95)
              << " mm, map version " << r.map_version;
    if (!std::isnan(first_s)) std::cout << ", first pose " << first_s << " s after the start";
    if (!r.problem.empty()) std::cout << ": " << r.problem;
    std::cout << "\n";
    robots_json.push_back({{"namespace", r.ns},
                           {"poses", r.error_mm.size()},
                           {"error_p50_mm", r.error_mm.empty() ? 0.0 : r.Quantile(0.5)},
                           {"error_p95_mm", r.error_mm.empty() ? 0.0 : r.Quantile(0.95)},
                           {"map_version", r.map_version},
                           {"first_pose_s", std::isnan(first_s) ? -1.0 : first_s}});
  }
  if (const auto path = args.GetOptional("json")) {
    WriteFileAtomic(*path, json::Line({{"passed", passed},
                                       {"elapsed_s", elapsed_s},
                                       {"map_version", served_version},
                                       {"robots", robots_json}}) +
                               "\n");
  }
  std::cout << "fleet check: " << (passed ? "passed" : "FAILED") << " after " << elapsed_s << " s"
            << std::endl;
  return passed ? 0 : 1;
}

}  // namespace

std::vector<CommandSpec> FleetCommands() {
  std::vector<OptionSpec> options = {
      {"robots", "LIST", "the robots' namespaces, comma- or space-separated", true},
      {"deadline-s", "S", "fail when not all pass within S seconds (default 60)", false, 0.001,
       std::numeric_limits<double>::infinity()},
      {"poses", "N", "poses matched to the simulator's truth each robot needs (default 30)", false,
       1, std::numeric_limits<double>::infinity()},
      {"max-error-mm", "E", "bound on each robot's p95 position error (default 5)", false, 1e-6,
       std::numeric_limits<double>::infinity()},
      {"map-version", "V", "count only poses on this map version", false, 1, 4294967295.0},
      {"same-map-version", "", "count only poses on the version the map server serves"},
      {"since-unix-ns", "T", "count only poses of frames taken at or after T (ns since 1970)"},
      {"first-pose-within-s", "S", "each robot's first counted pose within S s of T"},
      {"json", "FILE", "write the result as JSON"}};
  for (auto& o : DdsOptions()) options.push_back(o);
  return {{"fleet check", "check that every robot of a fleet localizes, on the map served", "",
           false, options,
           "Joins the domain (a late joiner), takes the served map (rt/zenith/landmark_map) and\n"
           "each robot's poses and simulator truth; exits 0 when every robot passes before the\n"
           "deadline, 1 otherwise, with a line per robot saying why.",
           RunFleetCheck}};
}

}  // namespace zenith::cli
