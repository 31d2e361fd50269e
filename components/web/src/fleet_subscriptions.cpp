// Discovery and subscriptions of the web monitor.
#include "zenith/web/fleet_subscriptions.hpp"

#include <chrono>
#include <thread>

#include "zenith/io/error.hpp"
#include "zenith/messages/messages.hpp"
#include "zenith/messages/topics.hpp"
#include "zenith/runtime/diagnostics.hpp"

namespace zenith::web {

namespace {

RobotPose FromMessage(const zenith_msgs_msg_dds__Pose_& m) {
  RobotPose p;
  p.stamp_ns = messages::FromStamp(m.header.stamp);
  p.x_m = m.x;
  p.y_m = m.y;
  p.yaw_rad = m.yaw;
  for (int i = 0; i < 9; ++i) p.covariance[i] = m.covariance[i];
  p.map_version = m.map_version;
  p.landmarks_used = static_cast<int>(m.landmarks_used._length);
  return p;
}

// rt/<ns>/zenith/pose -> <ns>; nullopt for any other topic.
std::optional<std::string> RobotOfTopic(const std::string& topic) {
  const std::string prefix = "rt/", suffix = std::string("/") + messages::topics::kPose;
  if (topic.size() <= prefix.size() + suffix.size() || topic.rfind(prefix, 0) != 0 ||
      topic.compare(topic.size() - suffix.size(), suffix.size(), suffix) != 0)
    return std::nullopt;
  return topic.substr(prefix.size(), topic.size() - prefix.size() - suffix.size());
}

}  // namespace

struct FleetSubscriptions::Robot {
  Robot(const dds::Participant& p, const std::string& ns)
      : poses(p, dds::RosTopicName(ns, messages::topics::kPose), dds::QosProfile::kState),
        truths(p, dds::RosTopicName(ns, messages::topics::kGroundTruth), dds::QosProfile::kState),
        overlays(p, dds::RosTopicName(ns, messages::topics::kDebugImageCompressed),
                 dds::QosProfile::kImage) {}
  dds::Subscriber<zenith_msgs_msg_dds__Pose_> poses, truths;
  dds::Subscriber<sensor_msgs_msg_dds__CompressedImage_> overlays;
};

FleetSubscriptions::FleetSubscriptions(const dds::Participant& participant, FleetView& view,
                                       std::vector<std::string> namespaces)
    : participant_(participant),
      view_(view),
      only_(namespaces.begin(), namespaces.end()),
      topics_(participant),
      maps_(participant, dds::RosTopicName("", messages::topics::kMap), dds::QosProfile::kMap),
      diagnostics_(participant, runtime::DiagnosticsTopic(), dds::QosProfile::kState) {
  for (const std::string& ns : only_) Follow(ns);
}

FleetSubscriptions::~FleetSubscriptions() = default;

void FleetSubscriptions::Follow(const std::string& ns) {
  if (robots_.count(ns)) return;
  robots_.emplace(ns, std::make_unique<Robot>(participant_, ns));
}

void FleetSubscriptions::Bad(const std::string& what) {
  ++bad_samples_;
  last_error_ = what;
}

std::vector<std::string> FleetSubscriptions::robots() const {
  std::vector<std::string> out;
  for (const auto& [ns, r] : robots_) out.push_back(ns);
  return out;
}

void FleetSubscriptions::Wait(std::chrono::milliseconds timeout) {
  if (robots_.empty()) {
    std::this_thread::sleep_for(timeout);
    return;
  }
  // The poses of one robot stand for all (a waitset over every robot's reader would be
  // rebuilt with every robot found; the poll interval bounds the latency anyway).
  robots_.begin()->second->poses.Wait(timeout);
}

void FleetSubscriptions::Poll() {
  const std::int64_t now_ns = messages::NowNs();
  if (only_.empty() && now_ns >= next_discovery_ns_) {
    next_discovery_ns_ = now_ns + 1'000'000'000;
    for (const std::string& topic : topics_.Poll())
      if (const auto ns = RobotOfTopic(topic)) Follow(*ns);
  }
  for (auto& [ns, r] : robots_) {
    r->poses.TakeEach(
        [&](const zenith_msgs_msg_dds__Pose_& m, const dds_sample_info_t&) {
          view_.AddPose(ns, FromMessage(m), messages::NowNs());
        },
        256);
    r->truths.TakeEach([&](const zenith_msgs_msg_dds__Pose_& m,
                           const dds_sample_info_t&) { view_.AddTruth(ns, FromMessage(m)); },
                       256);
    // Only the newest overlay matters.
    r->overlays.TakeEach([&](const sensor_msgs_msg_dds__CompressedImage_& m,
                             const dds_sample_info_t&) {
      try {
        view_.SetImageJpeg(ns, messages::RosCompressedJpeg(m), messages::FromStamp(m.header.stamp));
      } catch (const InputError& e) {
        Bad(std::string(r->overlays.topic_name()) + ": " + e.what());
      }
    });
  }
  maps_.TakeEach([&](const zenith_msgs_msg_dds__LandmarkMap_& m, const dds_sample_info_t&) {
    try {
      view_.SetMap(messages::ParseMap(m), m.map_id ? m.map_id : "", m.version);
    } catch (const InputError& e) {
      Bad(maps_.topic_name() + ": " + e.what());
    }
  });
  diagnostics_.TakeEach(
      [&](const diagnostic_msgs_msg_dds__DiagnosticArray_& m, const dds_sample_info_t&) {
        try {
          for (const runtime::ComponentReport& r : runtime::ParseDiagnostics(m)) {
            ComponentStatus s;
            s.node = r.name;
            s.hardware_id = r.hardware_id;
            s.level = static_cast<int>(r.report.level());
            s.summary = r.report.summary();
            for (const auto& v : r.report.values()) s.values.emplace_back(v.key, v.value);
            view_.SetComponent(s);
          }
        } catch (const InputError& e) {
          Bad(diagnostics_.topic_name() + ": " + e.what());
        }
      },
      64);
}

}  // namespace zenith::web
