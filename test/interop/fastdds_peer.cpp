// Zenith as a ROS 2 user meets it from a second DDS vendor: Fast DDS, with types that ROS 2's
// own tools made from ROS 2's message definitions (see CMakeLists.txt here), never from
// idl/. UDP on 127.0.0.1 only, no shared memory, no data sharing. Prints "ok: ..." and
// "FAIL: ..." lines and "figure: ..." lines; exits 1 when a check failed.
//
//   fastdds_peer check DOMAIN NAMESPACE MAP_IDS FX ROS_IMAGE_RATE_HZ
//       a running robot (camera, localizer, calibration) and map server: reads every topic
//       and checks the values, joins the map and tf_static late, checks the ROS 2 graph,
//       sends calibration requests and lifecycle commands and checks the answers, and
//       writes zenith_msgs/Pose on rt/fastdds/zenith/pose for our tools to read back.
//       Images are read with Fast DDS's default socket buffers; MAP_IDS is "2,4,16".
//   fastdds_peer driver DOMAIN FROM_NS TO_NS SECONDS
//       a ROS 2 camera driver: FROM_NS's camera/image_raw re-encoded in turn as mono8,
//       mono16, bgr8, rgb8 and bayer_rggb8 on TO_NS/driver/image_raw, and one bad sample in
//       ten; checks TO_NS's poses against FROM_NS's ground truth and that every bad sample
//       was counted by TO_NS's camera.
//   fastdds_peer images DOMAIN NAMESPACE RATE_HZ SECONDS
//       image_raw to two readers, one with Fast DDS's default socket buffers and one with
//       4 MB: received and lost (test/interop/image_rates.sh).
//   fastdds_peer secure DOMAIN READ_NS WRITE_NS SECONDS
//       a secured ROS 2 node on rmw_fastrtps, its enclave from ROS_SECURITY_*: reads
//       READ_NS's poses, writes its own on WRITE_NS, tries to write the fleet's map, and
//       prints what was received and which writers its permissions refused
//       (test/interop/fastdds_security_test.sh).
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "diagnostic_msgs/msg/DiagnosticArrayPubSubTypes.h"
#include "geometry_msgs/msg/PoseWithCovarianceStampedPubSubTypes.h"
#include "rmw_dds_common/msg/ParticipantEntitiesInfoPubSubTypes.h"
#include "sensor_msgs/msg/CameraInfoPubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "tf2_msgs/msg/TFMessagePubSubTypes.h"
#include "zenith_msgs/msg/CalibrationRequestPubSubTypes.h"
#include "zenith_msgs/msg/CalibrationResultPubSubTypes.h"
#include "zenith_msgs/msg/ComponentStatePubSubTypes.h"
#include "zenith_msgs/msg/ImagePubSubTypes.h"
#include "zenith_msgs/msg/LandmarkMapPubSubTypes.h"
#include "zenith_msgs/msg/LandmarkObservationsPubSubTypes.h"
#include "zenith_msgs/msg/LifecycleCommandPubSubTypes.h"
#include "zenith_msgs/msg/PosePubSubTypes.h"

namespace {

// A whole-number value of a node's report in a DiagnosticArray (ROS 2's diagnostic_msgs, as
// rqt_runtime_monitor reads Zenith's rt/diagnostics); -1 when the array has no such node or
// value.
long DiagnosticValue(const diagnostic_msgs::msg::DiagnosticArray& array, const std::string& node,
                     const std::string& key) {
  for (const auto& status : array.status()) {
    if (status.name() != node) continue;
    for (const auto& v : status.values()) {
      if (v.key() != key) continue;
      char* end = nullptr;
      const long n = std::strtol(v.value().c_str(), &end, 10);
      return end != v.value().c_str() && *end == '\0' ? n : -1;
    }
  }
  return -1;
}

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using Clock = std::chrono::steady_clock;

int failures = 0;
void Check(bool ok, const std::string& what) {
  std::printf("%s: %s\n", ok ? "ok" : "FAIL", what.c_str());
  std::fflush(stdout);
  if (!ok) ++failures;
}

using Gid = std::array<std::uint8_t, 16>;
Gid ToGid(const rtps::GUID_t& guid) {
  Gid gid{};
  std::memcpy(gid.data(), guid.guidPrefix.value, 12);
  std::memcpy(gid.data() + 12, guid.entityId.value, 4);
  return gid;
}

std::int64_t StampNs(const builtin_interfaces::msg::Time& t) {
  return std::int64_t{t.sec()} * 1000000000 + t.nanosec();
}

enum class Durability { kVolatile, kTransientLocal };
enum class Reliability { kBestEffort, kReliable };

// One Fast DDS participant on loopback, with what discovery told it about the others.
class Peer : public dds::DomainParticipantListener {
 public:
  struct RemoteParticipant {
    std::string name;
    std::string user_data;
  };

  // security: DDS Security properties (dds.sec.*), empty for an unsecured participant.
  Peer(int domain, const std::string& name, bool big_socket_buffers,
       const std::vector<std::pair<std::string, std::string>>& security = {}) {
    dds::DomainParticipantQos qos = dds::PARTICIPANT_QOS_DEFAULT;
    qos.name(name);
    for (const auto& [key, value] : security)
      qos.properties().properties().emplace_back(key, value);
    qos.transport().use_builtin_transports = false;  // no shared memory
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.emplace_back("127.0.0.1");
    udp->maxInitialPeersRange = 64;  // Cyclone's participant indices on this host
    if (big_socket_buffers) udp->receiveBufferSize = udp->sendBufferSize = 4 << 20;
    qos.transport().user_transports.push_back(udp);
    // Loopback has no multicast: unicast discovery to the participants on this host.
    rtps::Locator_t localhost;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(localhost, 127, 0, 0, 1);
    qos.wire_protocol().builtin.initialPeersList.push_back(localhost);
    participant_ = dds::DomainParticipantFactory::get_instance()->create_participant(
        domain, qos, this, dds::StatusMask::none());
    if (!participant_) {
      std::fprintf(stderr, "fastdds_peer: cannot create a participant on domain %d\n", domain);
      std::exit(2);
    }
    subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  }
  ~Peer() override {
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }

  template <typename PubSub>
  dds::Topic* TopicOf(const std::string& name) {
    if (auto* existing = participant_->find_topic(name, {0, 0})) return existing;
    dds::TypeSupport type(new PubSub());
    type.register_type(participant_);
    return participant_->create_topic(name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
  }
  template <typename PubSub>
  dds::DataReader* Reader(const std::string& topic, Reliability reliability, Durability durability,
                          int depth) {
    dds::DataReaderQos qos = dds::DATAREADER_QOS_DEFAULT;
    qos.reliability().kind = reliability == Reliability::kReliable
                                 ? dds::RELIABLE_RELIABILITY_QOS
                                 : dds::BEST_EFFORT_RELIABILITY_QOS;
    qos.durability().kind = durability == Durability::kTransientLocal
                                ? dds::TRANSIENT_LOCAL_DURABILITY_QOS
                                : dds::VOLATILE_DURABILITY_QOS;
    qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    qos.history().depth = depth;
    qos.data_sharing().off();
    return subscriber_->create_datareader(TopicOf<PubSub>(topic), qos);
  }
  template <typename PubSub>
  dds::DataWriter* Writer(const std::string& topic, Reliability reliability, int depth) {
    dds::DataWriterQos qos = dds::DATAWRITER_QOS_DEFAULT;
    qos.reliability().kind = reliability == Reliability::kReliable
                                 ? dds::RELIABLE_RELIABILITY_QOS
                                 : dds::BEST_EFFORT_RELIABILITY_QOS;
    qos.durability().kind = dds::VOLATILE_DURABILITY_QOS;
    qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    qos.history().depth = depth;
    qos.data_sharing().off();
    return publisher_->create_datawriter(TopicOf<PubSub>(topic), qos);
  }

  std::map<Gid, RemoteParticipant> Participants() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return participants_;
  }
  // Writers discovered on a topic.
  std::set<Gid> WritersOn(const std::string& topic) const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::set<Gid> found;
    for (const auto& [gid, name] : writers_)
      if (name == topic) found.insert(gid);
    return found;
  }

  void on_participant_discovery(dds::DomainParticipant*,
                                rtps::ParticipantDiscoveryInfo&& info) override {
    if (info.status != rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT) return;
    const auto& data = info.info.m_userData.data_vec();
    std::lock_guard<std::mutex> lock(mutex_);
    participants_[ToGid(info.info.m_guid)] = {info.info.m_participantName.to_string(),
                                              std::string(data.begin(), data.end())};
  }
  void on_publisher_discovery(dds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
    if (info.status != rtps::WriterDiscoveryInfo::DISCOVERED_WRITER) return;
    std::lock_guard<std::mutex> lock(mutex_);
    writers_[ToGid(info.info.guid())] = info.info.topicName().to_string();
  }

 private:
  dds::DomainParticipant* participant_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  dds::Publisher* publisher_ = nullptr;
  mutable std::mutex mutex_;
  std::map<Gid, RemoteParticipant> participants_;
  std::map<Gid, std::string> writers_;
};

// Takes every sample of a reader into a vector.
template <typename Msg>
struct Samples {
  explicit Samples(dds::DataReader* r) : reader(r) {}
  dds::DataReader* reader;
  std::vector<Msg> values;
  int Drain() {  // a reader the permissions refused is nullptr: nothing to take
    if (!reader) return 0;
    int n = 0;
    Msg msg;
    dds::SampleInfo info;
    while (reader->take_next_sample(&msg, &info) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      values.push_back(msg);
      ++n;
    }
    return n;
  }
};

// The answer with a request id (calibration results, component states) within 30 s, a
// deadline for a loaded machine.
template <typename Msg>
std::optional<Msg> AnswerTo(Samples<Msg>& answers, std::uint64_t request_id) {
  const auto end = Clock::now() + std::chrono::seconds(30);
  while (Clock::now() < end) {
    answers.Drain();
    for (const auto& a : answers.values)
      if (a.request_id() == request_id) return a;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return std::nullopt;
}

bool WaitMatched(dds::DataWriter* writer, double seconds) {
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  dds::PublicationMatchedStatus status;
  while (Clock::now() < end) {
    writer->get_publication_matched_status(status);
    if (status.current_count > 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

// Images lost from the gaps between stamps of a stream at rate_hz.
int LostFromStamps(std::vector<std::int64_t> stamps_ns, double rate_hz) {
  std::sort(stamps_ns.begin(), stamps_ns.end());
  const double period_ns = 1e9 / rate_hz;
  int lost = 0;
  for (std::size_t i = 1; i < stamps_ns.size(); ++i)
    lost += std::max(
        0, static_cast<int>(std::lround((stamps_ns[i] - stamps_ns[i - 1]) / period_ns)) - 1);
  return lost;
}

std::string Fmt(const char* format, double a, double b = 0, double c = 0) {
  char text[256];
  std::snprintf(text, sizeof text, format, a, b, c);
  return text;
}

// --- check ---------------------------------------------------------------------------

int RunCheck(int domain, const std::string& ns, const std::set<int>& map_ids, double fx,
             double ros_image_rate_hz) {
  const auto started = Clock::now();
  Peer peer(domain, "fastdds_peer", false);  // Fast DDS's default socket buffers
  // The images also to a reader with the 4 MB socket buffers the README asks of Fast DDS
  // users (with the default ones, most 300 kB images are lost: a figure, not a check).
  Peer tuned(domain, "fastdds_peer_4mb", true);
  const std::string rt = "rt/" + ns + "/";
  using R = Reliability;
  using D = Durability;
  Samples<geometry_msgs::msg::PoseWithCovarianceStamped> ros_poses{
      peer.Reader<geometry_msgs::msg::PoseWithCovarianceStampedPubSubType>(
          rt + "pose", R::kBestEffort, D::kVolatile, 100)};
  Samples<zenith_msgs::msg::Pose> poses{peer.Reader<zenith_msgs::msg::PosePubSubType>(
      rt + "zenith/pose", R::kBestEffort, D::kVolatile, 100)};
  Samples<zenith_msgs::msg::Pose> truth{peer.Reader<zenith_msgs::msg::PosePubSubType>(
      rt + "zenith/ground_truth", R::kBestEffort, D::kVolatile, 100)};
  Samples<tf2_msgs::msg::TFMessage> tf{peer.Reader<tf2_msgs::msg::TFMessagePubSubType>(
      rt + "tf", R::kBestEffort, D::kVolatile, 100)};
  Samples<zenith_msgs::msg::LandmarkObservations> observations{
      peer.Reader<zenith_msgs::msg::LandmarkObservationsPubSubType>(
          rt + "zenith/observations", R::kBestEffort, D::kVolatile, 100)};
  Samples<zenith_msgs::msg::Image> images{tuned.Reader<zenith_msgs::msg::ImagePubSubType>(
      rt + "zenith/image", R::kBestEffort, D::kVolatile, 5)};
  Samples<sensor_msgs::msg::Image> ros_images{peer.Reader<sensor_msgs::msg::ImagePubSubType>(
      rt + "camera/image_raw", R::kBestEffort, D::kVolatile, 5)};
  Samples<sensor_msgs::msg::CameraInfo> camera_info{
      peer.Reader<sensor_msgs::msg::CameraInfoPubSubType>(rt + "camera/camera_info", R::kReliable,
                                                          D::kTransientLocal, 1)};
  Samples<zenith_msgs::msg::ComponentState> states{
      peer.Reader<zenith_msgs::msg::ComponentStatePubSubType>(rt + "zenith/component_state",
                                                              R::kReliable, D::kVolatile, 100)};
  Samples<zenith_msgs::msg::CalibrationResult> calibration_results{
      peer.Reader<zenith_msgs::msg::CalibrationResultPubSubType>(rt + "zenith/calibration_result",
                                                                 R::kReliable, D::kVolatile, 32)};
  // Joining late: the map and the camera mount were published before this peer existed.
  Samples<zenith_msgs::msg::LandmarkMap> map{peer.Reader<zenith_msgs::msg::LandmarkMapPubSubType>(
      "rt/zenith/landmark_map", R::kReliable, D::kTransientLocal, 1)};
  Samples<tf2_msgs::msg::TFMessage> tf_static{peer.Reader<tf2_msgs::msg::TFMessagePubSubType>(
      rt + "tf_static", R::kReliable, D::kTransientLocal, 1)};
  Samples<rmw_dds_common::msg::ParticipantEntitiesInfo> graph{
      peer.Reader<rmw_dds_common::msg::ParticipantEntitiesInfoPubSubType>(
          "ros_discovery_info", R::kReliable, D::kTransientLocal, 100)};
  auto* calibration_requests = peer.Writer<zenith_msgs::msg::CalibrationRequestPubSubType>(
      rt + "zenith/calibration_request", R::kReliable, 32);
  auto* lifecycle = peer.Writer<zenith_msgs::msg::LifecycleCommandPubSubType>(
      rt + "zenith/lifecycle", R::kReliable, 32);
  auto* pose_out =
      peer.Writer<zenith_msgs::msg::PosePubSubType>("rt/fastdds/zenith/pose", R::kReliable, 10);

  Samples<sensor_msgs::msg::Image> tuned_images{tuned.Reader<sensor_msgs::msg::ImagePubSubType>(
      rt + "camera/image_raw", R::kBestEffort, D::kVolatile, 5)};
  auto drain_all = [&] {
    return tuned_images.Drain() + ros_poses.Drain() + poses.Drain() + truth.Drain() + tf.Drain() +
           observations.Drain() + images.Drain() + ros_images.Drain() + camera_info.Drain() +
           states.Drain() + calibration_results.Drain() + map.Drain() + tf_static.Drain() +
           graph.Drain();
  };
  std::uint32_t pose_sequence = 0;
  auto write_pose = [&] {  // a pose of our own, read back by `zenith echo`
    zenith_msgs::msg::Pose p;
    p.header().frame_id("map");
    p.header().stamp().sec(1700000000);
    p.header().stamp().nanosec(++pose_sequence);
    p.child_frame_id("fastdds_base_link");
    p.x(1.25);
    p.y(-3.5);
    p.yaw(0.75);
    p.landmarks_used({530, 1094});
    p.map_version(42);
    pose_out->write(&p);
  };
  // Collect for a while (the image stream at its rate, a few status periods).
  auto collect = [&](double seconds) {
    const auto end = Clock::now() + std::chrono::duration<double>(seconds);
    auto next_pose = Clock::now();
    while (Clock::now() < end) {
      drain_all();
      if (Clock::now() >= next_pose) {
        write_pose();
        next_pose += std::chrono::milliseconds(100);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  };
  // Discovery and the first samples, then a window where every stream is counted.
  const auto wait_end = Clock::now() + std::chrono::seconds(30);
  while (Clock::now() < wait_end && (ros_poses.values.empty() || ros_images.values.empty() ||
                                     map.values.empty() || graph.values.empty())) {
    drain_all();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  Check(
      !ros_poses.values.empty(),
      "discovery: Fast DDS reads Zenith's poses (" +
          Fmt("%.1f s after start", std::chrono::duration<double>(Clock::now() - started).count()) +
          ")");
  ros_images.values.clear();
  tuned_images.values.clear();
  const auto window_start = Clock::now();
  collect(6.0);
  const double window_s = std::chrono::duration<double>(Clock::now() - window_start).count();

  // Poses (ROS 2 type) against the simulator's ground truth, matched by stamp.
  std::map<std::int64_t, const zenith_msgs::msg::Pose*> truth_by_stamp;
  for (const auto& t : truth.values) truth_by_stamp[StampNs(t.header().stamp())] = &t;
  double max_error_mm = 0;
  int matched = 0;
  for (const auto& p : ros_poses.values) {
    auto it = truth_by_stamp.find(StampNs(p.header().stamp()));
    if (it == truth_by_stamp.end()) continue;
    ++matched;
    const auto& position = p.pose().pose().position();
    max_error_mm = std::max(max_error_mm, 1000 * std::hypot(position.x() - it->second->x(),
                                                            position.y() - it->second->y()));
  }
  Check(matched >= 20 && max_error_mm < 5.0,
        Fmt("geometry_msgs/PoseWithCovarianceStamped: %.0f poses against the ground truth, max "
            "error %.2f mm (< 5)",
            matched, max_error_mm));
  const bool frames_ok =
      std::all_of(ros_poses.values.begin(), ros_poses.values.end(), [](const auto& p) {
        const auto& c = p.pose().covariance();
        const auto& q = p.pose().pose().orientation();
        return p.header().frame_id() == "map" && c[0] > 0 && c[7] > 0 && c[35] > 0 &&
               std::abs(q.x() * q.x() + q.y() * q.y() + q.z() * q.z() + q.w() * q.w() - 1) < 1e-6;
      });
  Check(frames_ok, "PoseWithCovarianceStamped: frame map, positive variances, unit quaternion");

  // zenith_msgs/Pose: the same poses as the ROS 2 ones, the landmarks from the map.
  std::map<std::int64_t, const geometry_msgs::msg::PoseWithCovarianceStamped*> ros_by_stamp;
  for (const auto& p : ros_poses.values) ros_by_stamp[StampNs(p.header().stamp())] = &p;
  int same = 0, compared = 0;
  bool landmarks_in_map = true;
  for (const auto& p : poses.values) {
    for (auto id : p.landmarks_used()) landmarks_in_map = landmarks_in_map && map_ids.count(id);
    auto it = ros_by_stamp.find(StampNs(p.header().stamp()));
    if (it == ros_by_stamp.end()) continue;
    ++compared;
    const auto& position = it->second->pose().pose().position();
    if (position.x() == p.x() && position.y() == p.y() && p.child_frame_id() == "base_link" &&
        p.map_version() >= 1 && !p.landmarks_used().empty())
      ++same;
  }
  Check(compared >= 20 && same == compared && landmarks_in_map,
        Fmt("zenith_msgs/Pose: %.0f of %.0f equal to the ROS 2 pose of the same stamp, landmarks "
            "from the map",
            same, compared));

  // tf map -> base_link, the same translation as the pose.
  int tf_same = 0, tf_compared = 0;
  for (const auto& m : tf.values) {
    if (m.transforms().size() != 1) continue;
    const auto& t = m.transforms()[0];
    auto it = ros_by_stamp.find(StampNs(t.header().stamp()));
    if (it == ros_by_stamp.end()) continue;
    ++tf_compared;
    if (t.header().frame_id() == "map" && t.child_frame_id() == "base_link" &&
        t.transform().translation().x() == it->second->pose().pose().position().x())
      ++tf_same;
  }
  Check(tf_compared >= 20 && tf_same == tf_compared,
        Fmt("tf2_msgs/TFMessage: %.0f of %.0f map -> base_link equal to the pose", tf_same,
            tf_compared));

  // Observations: landmarks of the map, 3 to 16 dots in cells 0..15, a pitch.
  bool observations_ok = !observations.values.empty();
  for (const auto& o : observations.values)
    for (const auto& l : o.landmarks())
      observations_ok = observations_ok && map_ids.count(l.id()) && l.pitch_px() > 0 &&
                        l.dots().size() >= 3 && l.dots().size() <= 16 &&
                        std::all_of(l.dots().begin(), l.dots().end(),
                                    [](const auto& d) { return d.cell() < 16; });
  Check(observations_ok,
        Fmt("zenith_msgs/LandmarkObservations: %.0f samples, landmarks of the map, 3-16 dots each",
            observations.values.size()));

  const bool image_ok = !images.values.empty() &&
                        std::all_of(images.values.begin(), images.values.end(), [](const auto& i) {
                          return i.width() == 640 && i.height() == 480 &&
                                 i.data().size() == std::size_t{i.width()} * i.height() *
                                                        ((i.bits_per_pixel() + 7) / 8);
                        });
  Check(image_ok,
        Fmt("zenith_msgs/Image: %.0f images 640x480, data of width x height x bytes per pixel",
            images.values.size()));

  // sensor_msgs/Image and CameraInfo: the values of every image each reader received.
  std::vector<std::int64_t> image_stamps;
  bool ros_image_ok = !tuned_images.values.empty();
  std::set<std::int64_t> image_stamp_set;
  for (const auto* list : {&ros_images.values, &tuned_images.values}) {
    for (const auto& i : *list) {
      if (list == &ros_images.values) image_stamps.push_back(StampNs(i.header().stamp()));
      image_stamp_set.insert(StampNs(i.header().stamp()));
      ros_image_ok = ros_image_ok && i.encoding() == "mono8" && i.width() == 640 &&
                     i.height() == 480 && i.step() == 640 && i.data().size() == 640u * 480u &&
                     i.header().frame_id() == "camera";
    }
  }
  Check(ros_image_ok, Fmt("sensor_msgs/Image: %.0f mono8 640x480 images, step 640, frame camera",
                          ros_images.values.size() + tuned_images.values.size()));
  const int lost = LostFromStamps(image_stamps, ros_image_rate_hz);
  std::vector<std::int64_t> tuned_stamps;
  for (const auto& i : tuned_images.values) tuned_stamps.push_back(StampNs(i.header().stamp()));
  const int tuned_lost = LostFromStamps(tuned_stamps, ros_image_rate_hz);
  std::printf(
      "figure: camera/image_raw at %.1f Hz, %.1f s: Fast DDS reader with default socket buffers "
      "%zu "
      "received, %d lost (%.0f %%); with 4 MB buffers %zu received, %d lost\n",
      ros_image_rate_hz, window_s, ros_images.values.size(), lost,
      100.0 * lost / std::max<std::size_t>(1, ros_images.values.size() + lost),
      tuned_images.values.size(), tuned_lost);
  // At least half the nominal count: a loaded machine's simulator runs slower.
  Check(tuned_lost == 0 && tuned_images.values.size() >=
                               static_cast<std::size_t>(0.5 * ros_image_rate_hz * window_s),
        Fmt("camera/image_raw: none lost at %.1f Hz to a Fast DDS reader with 4 MB socket buffers "
            "(%.0f received)",
            ros_image_rate_hz, tuned_images.values.size()));
  bool info_ok = !camera_info.values.empty();
  for (const auto& c : camera_info.values)
    info_ok = info_ok && c.width() == 640 && c.height() == 480 && c.k()[0] == fx && c.k()[8] == 1 &&
              c.distortion_model() == "plumb_bob" && c.header().frame_id() == "camera" &&
              c.p()[0] > 0;
  Check(info_ok, Fmt("sensor_msgs/CameraInfo: 640x480, fx %.1f, plumb_bob, frame camera", fx));
  std::set<std::int64_t> info_stamps;
  for (const auto& c : camera_info.values) info_stamps.insert(StampNs(c.header().stamp()));
  const bool stamps_paired =
      !image_stamp_set.empty() && std::includes(info_stamps.begin(), info_stamps.end(),
                                                image_stamp_set.begin(), image_stamp_set.end());
  Check(stamps_paired, "camera_info: one with the stamp of every image_raw received");

  // Late joiner: the map and the mount.
  std::set<int> got_ids;
  if (!map.values.empty())
    for (const auto& l : map.values.back().landmarks()) got_ids.insert(l.id());
  Check(!map.values.empty() && got_ids == map_ids && map.values.back().version() >= 1 &&
            map_ids.count(map.values.back().reference_id()) &&
            !map.values.back().landmark_types().empty(),
        Fmt("zenith_msgs/LandmarkMap joined late (transient-local): the %.0f landmarks of the map "
            "file",
            map_ids.size()));
  bool mount_ok = tf_static.values.size() == 1 && tf_static.values[0].transforms().size() == 1;
  if (mount_ok) {
    const auto& t = tf_static.values[0].transforms()[0];
    const auto& q = t.transform().rotation();
    mount_ok = t.header().frame_id() == "base_link" && t.child_frame_id() == "camera" &&
               std::abs(t.transform().translation().z() - 0.30) < 1e-9 &&
               std::abs(q.x() * q.x() + q.y() * q.y() + q.z() * q.z() + q.w() * q.w() - 1) < 1e-6;
  }
  Check(mount_ok, "tf_static joined late: base_link -> camera, z 0.30 m");

  // Component states: each component of the robot, in its state.
  std::map<std::string, std::string> state_of;
  for (const auto& s : states.values) state_of[s.component_name()] = s.state();
  Check(state_of["camera"] == "active" && state_of["localizer"] == "active" &&
            state_of["calibration"] == "active",
        "zenith_msgs/ComponentState: camera, localizer, calibration active");

  // The ROS 2 graph: a named participant with ROS 2's enclave, its nodes and their writers.
  const auto participants = peer.Participants();
  const auto pose_writers = peer.WritersOn(rt + "pose");
  const auto image_writers = peer.WritersOn(rt + "camera/image_raw");
  std::map<Gid, rmw_dds_common::msg::ParticipantEntitiesInfo> graph_of;
  for (const auto& g : graph.values) graph_of[g.gid().data()] = g;
  bool graph_ok = false;
  std::string robot_name;
  for (const auto& [gid, info] : graph_of) {
    auto it = participants.find(gid);
    if (it == participants.end()) continue;
    bool camera_node = false, localizer_node = false;
    for (const auto& node : info.node_entities_info_seq()) {
      if (node.node_namespace().to_string() != "/" + ns) continue;
      for (const auto& w : node.writer_gid_seq()) {
        if (node.node_name().to_string() == "localizer" && pose_writers.count(w.data()))
          localizer_node = true;
        if (node.node_name().to_string() == "camera" && image_writers.count(w.data()))
          camera_node = true;
      }
    }
    if (camera_node && localizer_node) {
      graph_ok = it->second.user_data == "enclave=/;" && !it->second.name.empty();
      robot_name = it->second.name;
    }
  }
  Check(graph_ok, "ros_discovery_info: participant '" + robot_name +
                      "' (USER_DATA enclave=/;) lists nodes /" + ns + "/camera and /" + ns +
                      "/localizer with the writers of camera/image_raw and pose");

  // Calibration: request and answer, correlated by id.
  auto calibrate = [&](std::uint64_t id, const std::string& command, const std::string& pattern) {
    zenith_msgs::msg::CalibrationRequest r;
    r.request_id(id);
    r.command(command);
    r.pattern(pattern);
    r.rows(6);
    r.cols(9);
    r.square_m(0.025);
    r.views(0);
    calibration_requests->write(&r);
    auto answer = AnswerTo(calibration_results, id);
    if (!answer) answer.emplace().error("no answer within 30 s");
    return *answer;
  };
  Check(WaitMatched(calibration_requests, 10),
        "calibration_request: matched the calibration component");
  const auto bad = calibrate(9001, "start", "hexagons");
  Check(!bad.ok() && bad.error().find("pattern") != std::string::npos,
        "calibration: a bad pattern is refused: " + bad.error());
  const auto started_session = calibrate(9002, "start", "chessboard");
  Check(started_session.ok(),
        "calibration: start chessboard 6x9 accepted" +
            (started_session.ok() ? std::string() : ": " + started_session.error()));
  const auto capture = calibrate(9003, "capture", "chessboard");
  Check(!capture.ok() && capture.error().find("pattern is not in the frame") != std::string::npos,
        "calibration: capture on a ceiling frame answers " + capture.error());
  const auto cancel = calibrate(9004, "cancel", "");
  Check(cancel.ok(), "calibration: cancel accepted");

  // Lifecycle: the localizer deactivated and activated again; poses stop and resume.
  auto transition = [&](std::uint64_t id, const std::string& name) {
    zenith_msgs::msg::LifecycleCommand c;
    c.request_id(id);
    c.component_name("localizer");
    c.transition(name);
    lifecycle->write(&c);
    auto answer = AnswerTo(states, id);
    if (!answer) answer.emplace().message("no answer within 30 s");
    return *answer;
  };
  Check(WaitMatched(lifecycle, 10), "lifecycle: matched the container");
  const auto bogus = transition(9101, "explode");
  Check(bogus.result() == "failure" &&
            bogus.message().find("unknown transition") != std::string::npos,
        "lifecycle: an unknown transition fails: " + bogus.message());
  const auto down = transition(9102, "deactivate");
  Check(down.component_name() == "localizer" && down.state() == "inactive" &&
            down.result() == "success",
        "lifecycle: deactivate -> " + down.state() + " (" + down.result() + ")");
  collect(0.5);
  ros_poses.values.clear();
  collect(1.0);
  Check(ros_poses.values.empty(), Fmt("no poses while inactive (%.0f)", ros_poses.values.size()));
  const auto up = transition(9103, "activate");
  Check(up.state() == "active" && up.result() == "success",
        "lifecycle: activate -> " + up.state() + " (" + up.result() + ")");
  const auto resume_end = Clock::now() + std::chrono::seconds(10);
  while (Clock::now() < resume_end && ros_poses.values.empty()) collect(0.1);
  Check(!ros_poses.values.empty(), "poses resume after activate");

  std::printf("figure: check took %.1f s\n",
              std::chrono::duration<double>(Clock::now() - started).count());
  return failures ? 1 : 0;
}

// --- driver --------------------------------------------------------------------------

sensor_msgs::msg::Image Encode(const sensor_msgs::msg::Image& mono, const std::string& encoding) {
  sensor_msgs::msg::Image out;
  out.header(mono.header());
  out.width(mono.width());
  out.height(mono.height());
  out.encoding(encoding);
  out.is_bigendian(0);
  const auto& in = mono.data();
  const std::size_t w = mono.width(), h = mono.height();
  std::vector<std::uint8_t> data;
  if (encoding == "mono8" || encoding == "bayer_rggb8") {
    data = in;  // a grey scene seen through a Bayer mosaic: every site reads the same
    out.step(static_cast<std::uint32_t>(w));
  } else if (encoding == "mono16") {
    data.resize(w * h * 2);
    for (std::size_t i = 0; i < w * h; ++i) {  // little-endian, 8 bits scaled to 16
      const std::uint16_t v = static_cast<std::uint16_t>(in[i] * 257);
      data[2 * i] = static_cast<std::uint8_t>(v & 0xff);
      data[2 * i + 1] = static_cast<std::uint8_t>(v >> 8);
    }
    out.step(static_cast<std::uint32_t>(2 * w));
  } else {  // bgr8, rgb8: grey in every channel
    data.resize(w * h * 3);
    for (std::size_t i = 0; i < w * h; ++i) data[3 * i] = data[3 * i + 1] = data[3 * i + 2] = in[i];
    out.step(static_cast<std::uint32_t>(3 * w));
  }
  out.data(std::move(data));
  return out;
}

int RunDriver(int domain, const std::string& from_ns, const std::string& to_ns, double seconds) {
  Peer peer(domain, "fastdds_camera_driver", true);
  using R = Reliability;
  using D = Durability;
  Samples<sensor_msgs::msg::Image> source{peer.Reader<sensor_msgs::msg::ImagePubSubType>(
      "rt/" + from_ns + "/camera/image_raw", R::kBestEffort, D::kVolatile, 10)};
  Samples<zenith_msgs::msg::Pose> truth{peer.Reader<zenith_msgs::msg::PosePubSubType>(
      "rt/" + from_ns + "/zenith/ground_truth", R::kBestEffort, D::kVolatile, 200)};
  Samples<zenith_msgs::msg::Pose> source_poses{peer.Reader<zenith_msgs::msg::PosePubSubType>(
      "rt/" + from_ns + "/zenith/pose", R::kBestEffort, D::kVolatile, 200)};
  Samples<zenith_msgs::msg::Pose> poses{peer.Reader<zenith_msgs::msg::PosePubSubType>(
      "rt/" + to_ns + "/zenith/pose", R::kBestEffort, D::kVolatile, 200)};
  Samples<diagnostic_msgs::msg::DiagnosticArray> states{
      peer.Reader<diagnostic_msgs::msg::DiagnosticArrayPubSubType>("rt/diagnostics", R::kReliable,
                                                                   D::kVolatile, 100)};
  Samples<sensor_msgs::msg::CameraInfo> source_info{
      peer.Reader<sensor_msgs::msg::CameraInfoPubSubType>("rt/" + from_ns + "/camera/camera_info",
                                                          R::kReliable, D::kTransientLocal, 1)};
  auto* out = peer.Writer<sensor_msgs::msg::ImagePubSubType>("rt/" + to_ns + "/driver/image_raw",
                                                             R::kReliable, 10);
  auto* info_out = peer.Writer<sensor_msgs::msg::CameraInfoPubSubType>(
      "rt/" + to_ns + "/driver/camera_info", R::kReliable, 10);
  Check(WaitMatched(out, 20) && WaitMatched(info_out, 5),
        "driver: " + to_ns + "'s camera subscribes driver/image_raw and driver/camera_info");
  int bad_infos = 0;

  const std::vector<std::string> encodings = {"mono8", "mono16", "bgr8", "rgb8", "bayer_rggb8"};
  std::map<std::string, int> sent;
  int bad_sent = 0, relayed = 0;
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < end) {
    truth.Drain();
    source_poses.Drain();
    poses.Drain();
    states.Drain();
    source.values.clear();
    source.Drain();
    source_info.Drain();
    for (const auto& mono : source.values) {
      ++relayed;
      if (!source_info.values.empty()) {  // the camera model beside each image, same stamp
        auto info = source_info.values.back();
        info.header(mono.header());
        if (relayed == 25) {  // once: an uncalibrated model (K all zero) is refused
          info.k().fill(0.0);
          ++bad_infos;
        }
        info_out->write(&info);
      }
      if (relayed % 10 == 0) {  // one bad sample in ten: a wrong size, then a wrong encoding
        auto bad = Encode(mono, "mono8");
        if ((relayed / 10) % 2) {
          bad.data().resize(bad.data().size() / 2);
        } else {
          bad.encoding("yuv422_yuy2");
        }
        out->write(&bad);
        ++bad_sent;
        continue;
      }
      const std::string& encoding = encodings[relayed % encodings.size()];
      auto image = Encode(mono, encoding);
      out->write(&image);
      ++sent[encoding];
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  // The last poses and statuses (statuses come once a second).
  const auto settle = Clock::now() + std::chrono::milliseconds(2500);
  while (Clock::now() < settle) {
    truth.Drain();
    source_poses.Drain();
    poses.Drain();
    states.Drain();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }

  std::map<std::int64_t, const zenith_msgs::msg::Pose*> truth_by_stamp;
  for (const auto& t : truth.values) truth_by_stamp[StampNs(t.header().stamp())] = &t;
  auto errors = [&](const std::vector<zenith_msgs::msg::Pose>& list, int* matched) {
    double max_mm = 0;
    *matched = 0;
    for (const auto& p : list) {
      auto it = truth_by_stamp.find(StampNs(p.header().stamp()));
      if (it == truth_by_stamp.end()) continue;
      ++*matched;
      max_mm =
          std::max(max_mm, 1000 * std::hypot(p.x() - it->second->x(), p.y() - it->second->y()));
    }
    return max_mm;
  };
  int matched_driver = 0, matched_sim = 0;
  const double max_driver_mm = errors(poses.values, &matched_driver);
  const double max_sim_mm = errors(source_poses.values, &matched_sim);
  std::ostringstream by_encoding;
  for (const auto& [encoding, n] : sent) by_encoding << " " << encoding << " " << n;
  std::printf("figure: driver relayed %d images (%s), %d bad\n", relayed,
              by_encoding.str().c_str() + 1, bad_sent);
  std::printf(
      "figure: poses from source ros2: %d, max error %.2f mm; from source sim (the same frames): "
      "%d, max error %.2f mm\n",
      matched_driver, max_driver_mm, matched_sim, max_sim_mm);
  const int good_sent = relayed - bad_sent;
  Check(matched_driver >= 0.8 * good_sent && good_sent >= 20,
        Fmt("source ros2: %.0f poses for %.0f good images in five encodings", matched_driver,
            good_sent));
  Check(max_driver_mm < 5.0, Fmt("source ros2: max error %.2f mm, within source sim's tolerance (5 "
                                 "mm; sim itself %.2f mm)",
                                 max_driver_mm, max_sim_mm));
  // The camera's count on rt/diagnostics, the latest.
  long unreadable = -1;
  for (const auto& a : states.values)
    if (const long n = DiagnosticValue(a, "/" + to_ns + "/camera", "unreadable"); n >= 0)
      unreadable = n;
  Check(unreadable == bad_sent + bad_infos,
        Fmt("source ros2: every bad sample counted in the camera's status (%.0f of %.0f)",
            unreadable, bad_sent + bad_infos));
  // The driver's camera model, on the robot's own camera_info for the mapper.
  Samples<sensor_msgs::msg::CameraInfo> model{peer.Reader<sensor_msgs::msg::CameraInfoPubSubType>(
      "rt/" + to_ns + "/camera/camera_info", R::kReliable, D::kTransientLocal, 1)};
  const auto model_end = Clock::now() + std::chrono::seconds(5);
  while (Clock::now() < model_end && model.values.empty()) {
    model.Drain();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  Check(!model.values.empty() && !source_info.values.empty() &&
            model.values.back().k() == source_info.values.back().k() &&
            model.values.back().width() == source_info.values.back().width() &&
            model.values.back().k()[0] > 0,
        "source ros2: the driver's camera_info republished on " + to_ns + "/camera/camera_info" +
            (model.values.empty() ? std::string() : Fmt(" (fx %.1f)", model.values.back().k()[0])));
  return failures ? 1 : 0;
}

// --- secure --------------------------------------------------------------------------

// DDS Security for Fast DDS from ROS 2's environment, as rmw_fastrtps reads it: the
// enclave's folder in the keystore and the builtin plugins' properties naming its files.
// Empty when ROS_SECURITY_ENABLE is not "true".
std::vector<std::pair<std::string, std::string>> SecurityFromRosEnvironment() {
  const char* enable = std::getenv("ROS_SECURITY_ENABLE");
  if (!enable || std::string(enable) != "true") return {};
  const char* keystore = std::getenv("ROS_SECURITY_KEYSTORE");
  const char* enclave = std::getenv("ROS_SECURITY_ENCLAVE");
  if (!keystore || !enclave) {
    std::fprintf(stderr, "fastdds_peer: ROS_SECURITY_KEYSTORE and ROS_SECURITY_ENCLAVE needed\n");
    std::exit(2);
  }
  const std::string dir = "file://" + std::string(keystore) + "/enclaves" + enclave + "/";
  const std::string auth = "dds.sec.auth.builtin.PKI-DH.";
  const std::string access = "dds.sec.access.builtin.Access-Permissions.";
  return {{"dds.sec.auth.plugin", "builtin.PKI-DH"},
          {auth + "identity_ca", dir + "identity_ca.cert.pem"},
          {auth + "identity_certificate", dir + "cert.pem"},
          {auth + "private_key", dir + "key.pem"},
          {"dds.sec.access.plugin", "builtin.Access-Permissions"},
          {access + "permissions_ca", dir + "permissions_ca.cert.pem"},
          {access + "governance", dir + "governance.p7s"},
          {access + "permissions", dir + "permissions.p7s"},
          {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"}};
}

// A Fast DDS participant in the enclave of the environment, as a ROS 2 node on
// rmw_fastrtps would be: reads READ_NS's poses, writes poses of its own on WRITE_NS ("-"
// for none) for SECONDS, and tries to write the fleet's map. Prints what it got; the
// test decides what it should have got.
int RunSecure(int domain, const std::string& read_ns, const std::string& write_ns, double seconds) {
  const auto security = SecurityFromRosEnvironment();
  Peer peer(domain, "fastdds_secure_peer", false, security);
  using R = Reliability;
  Samples<zenith_msgs::msg::Pose> poses{peer.Reader<zenith_msgs::msg::PosePubSubType>(
      "rt/" + read_ns + "/zenith/pose", R::kBestEffort, Durability::kVolatile, 100)};
  dds::DataWriter* pose_out = write_ns == "-"
                                  ? nullptr
                                  : peer.Writer<zenith_msgs::msg::PosePubSubType>(
                                        "rt/" + write_ns + "/zenith/pose", R::kReliable, 10);
  dds::DataWriter* map_out = peer.Writer<zenith_msgs::msg::LandmarkMapPubSubType>(
      "rt/zenith/landmark_map", R::kReliable, 1);
  if (write_ns != "-")
    std::printf("pose writer on rt/%s/zenith/pose: %s\n", write_ns.c_str(),
                pose_out ? "created" : "refused");
  std::printf("map writer on rt/zenith/landmark_map: %s\n", map_out ? "created" : "refused");
  std::uint32_t sequence = 0;
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < end) {
    if (pose_out) {
      zenith_msgs::msg::Pose p;
      p.header().frame_id("map");
      p.header().stamp().sec(1700000000);
      p.header().stamp().nanosec(++sequence);
      p.child_frame_id("fastdds_secure_base_link");
      p.x(2.5);
      pose_out->write(&p);
    }
    poses.Drain();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::printf("poses received on rt/%s/zenith/pose: %zu\n", read_ns.c_str(), poses.values.size());
  std::fflush(stdout);
  return 0;
}

// --- images --------------------------------------------------------------------------

int RunImages(int domain, const std::string& ns, double rate_hz, double seconds) {
  Peer plain(domain, "fastdds_image_reader", false),
      tuned(domain, "fastdds_image_reader_4mb", true);
  const std::string topic = "rt/" + ns + "/camera/image_raw";
  Samples<sensor_msgs::msg::Image> plain_images{plain.Reader<sensor_msgs::msg::ImagePubSubType>(
      topic, Reliability::kBestEffort, Durability::kVolatile, 5)};
  Samples<sensor_msgs::msg::Image> tuned_images{tuned.Reader<sensor_msgs::msg::ImagePubSubType>(
      topic, Reliability::kBestEffort, Durability::kVolatile, 5)};
  Samples<diagnostic_msgs::msg::DiagnosticArray> states{
      tuned.Reader<diagnostic_msgs::msg::DiagnosticArrayPubSubType>(
          "rt/diagnostics", Reliability::kReliable, Durability::kVolatile, 100)};
  // The next camera status: the images published so far.
  auto next_count = [&](const Clock::time_point& deadline) {
    states.values.clear();
    while (Clock::now() < deadline) {
      plain_images.Drain();
      tuned_images.Drain();
      states.Drain();
      // The images the camera has published, from its report on rt/diagnostics.
      for (const auto& a : states.values)
        if (const long n = DiagnosticValue(a, "/" + ns + "/camera", "ros_images_sent"); n >= 0)
          return n;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return -1L;
  };
  const auto first_end = Clock::now() + std::chrono::seconds(20);
  while (Clock::now() < first_end && tuned_images.Drain() == 0)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  next_count(Clock::now() + std::chrono::seconds(5));  // a status in flight may be stale
  const long published_before = next_count(Clock::now() + std::chrono::seconds(5));
  plain_images.values.clear();
  tuned_images.values.clear();
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < end) {
    plain_images.Drain();
    tuned_images.Drain();
    states.Drain();  // statuses from within the window are not its end
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const long published = next_count(Clock::now() + std::chrono::seconds(5)) - published_before;
  if (published_before < 0 || published <= 0) {
    std::printf("FAIL: no camera status with the count of images published\n");
    return 1;
  }
  auto report = [&](const char* what, std::size_t received) {
    const long lost = std::max(0L, published - static_cast<long>(received));
    std::printf("figure: %.1f Hz, %s: %zu of %ld received, %ld lost (%.1f %%)\n", rate_hz, what,
                received, published, lost, 100.0 * lost / published);
  };
  report("Fast DDS default socket buffers", plain_images.values.size());
  report("4 MB socket buffers", tuned_images.values.size());
  return tuned_images.values.empty() ? 1 : 0;
}

std::set<int> ParseIds(const std::string& text) {
  std::set<int> ids;
  std::stringstream s(text);
  for (std::string id; std::getline(s, id, ',');) ids.insert(std::atoi(id.c_str()));
  return ids;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args.size() == 6 && args[0] == "check")
    return RunCheck(std::atoi(args[1].c_str()), args[2], ParseIds(args[3]),
                    std::atof(args[4].c_str()), std::atof(args[5].c_str()));
  if (args.size() == 5 && args[0] == "driver")
    return RunDriver(std::atoi(args[1].c_str()), args[2], args[3], std::atof(args[4].c_str()));
  if (args.size() == 5 && args[0] == "images")
    return RunImages(std::atoi(args[1].c_str()), args[2], std::atof(args[3].c_str()),
                     std::atof(args[4].c_str()));
  if (args.size() == 5 && args[0] == "secure")
    return RunSecure(std::atoi(args[1].c_str()), args[2], args[3], std::atof(args[4].c_str()));
  std::fprintf(stderr,
               "usage: fastdds_peer check DOMAIN NAMESPACE MAP_IDS FX ROS_IMAGE_RATE_HZ\n"
               "       fastdds_peer driver DOMAIN FROM_NS TO_NS SECONDS\n"
               "       fastdds_peer images DOMAIN NAMESPACE RATE_HZ SECONDS\n"
               "       fastdds_peer secure DOMAIN READ_NS WRITE_NS SECONDS  (ROS_SECURITY_*)\n");
  return 2;
}
