// The components in one process with real Cyclone participants, fed garbage on their
// inputs: each sample is refused with a reason, counted, and the component keeps working.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <thread>

#include "support/test_domain.hpp"
#include "zenith/calib/calibration.hpp"
#include "zenith/camera/simulated_camera.hpp"
#include "zenith/dds/ros_graph.hpp"
#include "zenith/messages/messages.hpp"
#include "zenith/messages/topics.hpp"
#include "zenith/runtime/container.hpp"
#include "zenith/sim/scenario.hpp"

namespace zenith {
namespace {

using Clock = std::chrono::steady_clock;
const std::string kConfig = "file://" ZENITH_SOURCE_DIR "/config/cyclonedds-loopback.xml";
const std::string kCalibration = ZENITH_SOURCE_DIR "/config/calibration/sim_640x480.yaml";
const std::string kMap = ZENITH_SOURCE_DIR "/config/maps/demo_warehouse.yaml";

// A status value: its count (-1 when absent) or its text (empty when absent). Tests read
// the named values, not the display line.
long long Count(const runtime::StatusReport& status, const std::string& key) {
  return status.Integer(key).value_or(-1);
}
std::string Value(const runtime::StatusReport& status, const std::string& key) {
  return status.Get(key).value_or("");
}
bool Has(const runtime::StatusReport& status, const std::string& key, const std::string& part) {
  return Value(status, key).find(part) != std::string::npos;
}

template <typename Predicate>
bool WaitUntil(Predicate done, std::chrono::seconds timeout = std::chrono::seconds(10)) {
  const auto end = Clock::now() + timeout;
  while (!done()) {
    if (Clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

// The other side of a localizer: its poses and the fleet's map topic.
struct MapAndPoses {
  MapAndPoses(const dds::Participant& p, const std::string& ns)
      : poses(p, dds::RosTopicName(ns, messages::topics::kPose), dds::QosProfile::kState),
        maps(p, dds::RosTopicName("", messages::topics::kMap), dds::QosProfile::kMap) {}
  // True once the localizer under test is matched in both directions.
  bool Matched() {
    return WaitUntil([&] { return maps.Matched() > 0 && poses.Matched() > 0; });
  }
  dds::Subscriber<zenith_msgs_msg_dds__Pose_> poses;
  dds::Publisher<zenith_msgs_msg_dds__LandmarkMap_> maps;
};

class ComponentsUnderGarbage : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { runtime::LoadComponentLibrary(ZENITH_COMPONENTS_LIBRARY, {}); }
  const dds_domainid_t domain_ = test::LeaseTestDomain();
  const std::string ns_ = "garbage" + std::to_string(::getpid());
  runtime::ComponentContext context_{std::make_shared<dds::Participant>(domain_, kConfig), ns_};
  dds::Participant peer_{domain_, kConfig};

  std::unique_ptr<runtime::Component> Make(const std::string& type, const std::string& params) {
    auto c = runtime::Registry::Instance().Create(type, "under_test");
    EXPECT_TRUE(c) << type;
    c->parameters().LoadYaml(params, "test");
    c->Bind(context_);
    std::string why;
    EXPECT_EQ(c->Apply(runtime::Transition::kConfigure, &why), runtime::Result::kSuccess) << why;
    EXPECT_EQ(c->Apply(runtime::Transition::kActivate, &why), runtime::Result::kSuccess) << why;
    return c;
  }
  // A localizer on the camera's channel, with the demo map from its file.
  std::unique_ptr<runtime::Component> MakeLocalizer(const std::string& extra = "") {
    return Make("zenith::LocalizerComponent",
                "{calibration: " + kCalibration + ", map: " + kMap + extra + "}");
  }
  // A frame of the simulated ceiling under landmark 38.
  std::shared_ptr<const camera::Frame> Frame() {
    camera::SimulatedCameraOptions o;
    o.scene.map = LoadLandmarkMap(kMap);
    o.camera = LoadCameraInfo(kCalibration);
    o.trajectory = {{0.0, 1.6, 1.4, 0.2}};
    camera::SimulatedCamera source(o);
    return std::make_shared<const camera::Frame>(*source.Next());
  }
};

TEST_F(ComponentsUnderGarbage, LocalizerRefusesABadMapAndKeepsLocalizing) {
  auto localizer = MakeLocalizer();
  MapAndPoses peer(peer_, ns_);
  auto& poses = peer.poses;
  auto& maps = peer.maps;
  ASSERT_TRUE(peer.Matched());
  // Two landmarks with one ID and an unknown type.
  LandmarkMap bad;
  bad.landmarks = {MapLandmark{}, MapLandmark{}};
  bad.landmarks[0].id = bad.landmarks[1].id = 2;
  bad.landmarks[1].type = "no_such_type";
  messages::MapMessage message(bad, "site", 7, 0);
  maps.Write(message.get());
  ASSERT_TRUE(WaitUntil([&] { return Count(localizer->Status(), "bad_samples") == 1; }))
      << localizer->Status().ToText();
  EXPECT_TRUE(Has(localizer->Status(), "last_error", "landmark map sample (version 7)"))
      << localizer->Status().ToText();

  auto frames = context_.channels->Get<camera::Frame>("frames");
  int received = 0;
  ASSERT_TRUE(WaitUntil([&] {
    frames->Publish(Frame());
    poses.Wait(std::chrono::milliseconds(100));
    poses.TakeEach([&](const zenith_msgs_msg_dds__Pose_& p, const dds_sample_info_t&) {
      EXPECT_EQ(p.map_version, 0u);  // still the file's map
      EXPECT_NEAR(p.x, 1.6, 0.01);
      ++received;
    });
    return received > 0;
  }));
  EXPECT_EQ(localizer->state(), runtime::State::kActive);
}

TEST_F(ComponentsUnderGarbage, LocalizerSwitchesToANewMapBetweenFrames) {
  auto localizer = MakeLocalizer();
  MapAndPoses peer(peer_, ns_);
  auto& poses = peer.poses;
  auto& maps = peer.maps;
  ASSERT_TRUE(peer.Matched());
  // Version 9: the whole map 0.25 m further along x, so the robot is too. It moves the
  // reference: taken only with the replace flag.
  LandmarkMap moved = LoadLandmarkMap(kMap);
  for (auto& l : moved.landmarks) l.x_m += 0.25;
  messages::MapMessage message(moved, "site", 9, 0, true);
  maps.Write(message.get());
  auto frames = context_.channels->Get<camera::Frame>("frames");
  const auto frame = Frame();
  bool switched = false;
  ASSERT_TRUE(WaitUntil([&] {
    frames->Publish(frame);
    poses.Wait(std::chrono::milliseconds(100));
    poses.TakeEach([&](const zenith_msgs_msg_dds__Pose_& p, const dds_sample_info_t&) {
      if (p.map_version == 9) {
        EXPECT_NEAR(p.x, 1.6 + 0.25, 0.01);
        switched = true;
      } else {
        EXPECT_NEAR(p.x, 1.6, 0.01);  // the old map, until the switch
      }
    });
    return switched;
  })) << localizer->Status().ToText();
  const runtime::StatusReport status = localizer->Status();
  EXPECT_EQ(Count(status, "map_version"), 9) << status.ToText();
  EXPECT_EQ(Count(status, "map_landmarks"), 12);
  EXPECT_EQ(Value(status, "map_id"), "site");
}

// What a map server with a bug, an operator's typo or a stale file would publish: each
// refused or held back with its reason, the map in use kept.
TEST_F(ComponentsUnderGarbage, LocalizerTakesMapUpdatesByTheRules) {
  auto localizer = MakeLocalizer();
  MapAndPoses peer(peer_, ns_);
  ASSERT_TRUE(peer.Matched());
  const LandmarkMap file_map = LoadLandmarkMap(kMap);
  // Offers a map and waits for the status to show `expected`: a count (a whole number) or
  // a part of the last refusal.
  const auto offer = [&](const LandmarkMap& map, const std::string& id, std::uint32_t version,
                         bool replace, const std::string& key, const std::string& expected) {
    messages::MapMessage message(map, id, version, 0, replace);
    peer.maps.Write(message.get());
    EXPECT_TRUE(WaitUntil([&] {
      // The localizer takes updates between frames.
      context_.channels->Get<camera::Frame>("frames")->Publish(Frame());
      const runtime::StatusReport status = localizer->Status();
      return key == "last_map_refusal" ? Has(status, key, expected)
                                       : Value(status, key) == expected;
    })) << key
        << " " << expected << "\n  status: " << localizer->Status().ToText();
  };
  LandmarkMap shifted = file_map;  // a small survey correction: taken
  for (auto& l : shifted.landmarks)
    if (l.id != file_map.reference_id.value_or(-1)) l.y_m += 0.01;
  offer(shifted, "site", 5, false, "maps_taken", "1");
  EXPECT_EQ(Count(localizer->Status(), "map_version"), 5);
  offer(shifted, "site", 5, false, "maps_republished", "1");  // the server restarted
  offer(LandmarkMap{}, "site", 1000, false, "last_map_refusal",
        "removes 12 of the 12 landmarks; held back");
  LandmarkMap moved = shifted;
  for (auto& l : moved.landmarks) l.x_m += 1.0;
  offer(moved, "site", 6, false, "last_map_refusal", "moves the reference landmark");
  LandmarkMap mirrored = shifted;
  mirrored.landmark_types.begin()->second.mirrored =
      !mirrored.landmark_types.begin()->second.mirrored;
  offer(mirrored, "site", 7, false, "last_map_refusal",
        "(pitch, dot size or handedness); held back");
  offer(shifted, "site", 4, false, "last_map_refusal", "older than the version in use, 5");
  offer(moved, "site", 5, false, "last_map_refusal", "the version in use, with other content");
  offer(shifted, "another_site", 8, false, "last_map_refusal", "not the map followed ('site')");
  offer(shifted, "", 9, false, "last_map_refusal", "no map_id");
  const runtime::StatusReport status = localizer->Status();
  EXPECT_EQ(Count(status, "map_version"), 5) << status.ToText();
  EXPECT_EQ(Count(status, "map_landmarks"), 12);
  EXPECT_EQ(Value(status, "map_id"), "site");
  EXPECT_EQ(Count(status, "maps_taken"), 1);
  EXPECT_EQ(Count(status, "maps_republished"), 1);
  EXPECT_EQ(Count(status, "maps_refused"), 4);
  EXPECT_EQ(Count(status, "maps_held_back"), 3);
  EXPECT_TRUE(Has(status, "last_map_refusal", "(from writer ")) << status.ToText();
  // An explicit replacement is taken.
  offer(moved, "site", 10, true, "maps_taken", "2");
  EXPECT_EQ(Count(localizer->Status(), "map_version"), 10);
}

TEST_F(ComponentsUnderGarbage, LocalizerRefusesACalibrationOfAnotherSize) {
  auto localizer = MakeLocalizer();
  dds::Publisher<zenith_msgs_msg_dds__CalibrationResult_> results(
      peer_, dds::RosTopicName(ns_, messages::topics::kCalibrationResult),
      dds::QosProfile::kCommand);
  ASSERT_TRUE(WaitUntil([&] { return results.Matched() > 0; }));
  messages::CalibrationOutcome outcome;
  outcome.ok = true;
  outcome.camera = MakeIdealCamera(512, 512, 380.0);
  outcome.calibration_file = ZENITH_SOURCE_DIR "/test/data/calibration/fake_gv_512.yaml";
  messages::CalibrationResultMessage message(outcome);
  results.Write(message.get());
  ASSERT_TRUE(WaitUntil([&] {
    return Has(localizer->Status(), "last_error", "for 512x512 images, the camera's are 640x480");
  })) << localizer->Status().ToText();
  EXPECT_EQ(localizer->state(), runtime::State::kActive);
}

// A calibration made on another host: the result's content is the model, the file it
// names does not exist here. And the camera mount on tf_static for a late joiner.
TEST_F(ComponentsUnderGarbage, LocalizerTakesACalibrationFromTheResultAndPublishesItsMount) {
  auto localizer = MakeLocalizer(", robot: " ZENITH_SOURCE_DIR "/config/robots/offset_mount.yaml");
  dds::Subscriber<tf2_msgs_msg_dds__TFMessage_> mounts(
      peer_, dds::RosTopicName(ns_, messages::topics::kTfStatic), dds::QosProfile::kLatched);
  bool mounted = false;
  ASSERT_TRUE(WaitUntil([&] {
    mounts.Wait(std::chrono::milliseconds(50));
    mounts.TakeEach([&](const tf2_msgs_msg_dds__TFMessage_& m, const dds_sample_info_t&) {
      ASSERT_EQ(m.transforms._length, 1u);
      const auto& t = m.transforms._buffer[0];
      EXPECT_STREQ(t.header.frame_id, "base_link");
      EXPECT_STREQ(t.child_frame_id, "camera");
      // config/robots/offset_mount.yaml: 0.15, 0.06, 0.42 m, turned 90 degrees about z.
      EXPECT_NEAR(t.transform.translation.x, 0.15, 1e-12);
      EXPECT_NEAR(t.transform.translation.y, 0.06, 1e-12);
      EXPECT_NEAR(t.transform.translation.z, 0.42, 1e-12);
      EXPECT_NEAR(t.transform.rotation.z, std::sqrt(0.5), 1e-5);
      EXPECT_NEAR(t.transform.rotation.w, std::sqrt(0.5), 1e-5);
      mounted = true;
    });
    return mounted;
  }));
  dds::Publisher<zenith_msgs_msg_dds__CalibrationResult_> results(
      peer_, dds::RosTopicName(ns_, messages::topics::kCalibrationResult),
      dds::QosProfile::kCommand);
  ASSERT_TRUE(WaitUntil([&] { return results.Matched() > 0; }));
  messages::CalibrationOutcome outcome;
  outcome.ok = true;
  outcome.request_id = 41;
  outcome.camera = MakeIdealCamera(640, 480, 402.0);
  outcome.camera.distortion = {-0.01, 0.002, 0, 0, 0, 0, 0, 0};
  outcome.calibration_file = "/on/another/host/calibration.yaml";
  messages::CalibrationResultMessage message(outcome);
  results.Write(message.get());
  ASSERT_TRUE(WaitUntil([&] { return Count(localizer->Status(), "calibrations_taken") == 1; }))
      << localizer->Status().ToText();
  EXPECT_FALSE(Has(localizer->Status(), "last_error", "calibration rejected"))
      << localizer->Status().ToText();
  // A failed session's result is not a calibration: nothing taken, nothing rejected.
  messages::CalibrationOutcome failed;
  failed.request_id = 42;
  failed.error = "too few views";
  messages::CalibrationResultMessage failed_message(failed);
  results.Write(failed_message.get());
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(Count(localizer->Status(), "calibrations_taken"), 1) << localizer->Status().ToText();
  EXPECT_EQ(localizer->state(), runtime::State::kActive);
}

TEST_F(ComponentsUnderGarbage, LocalizerRefusesMalformedImages) {
  auto localizer = MakeLocalizer(", frames: dds");
  dds::Publisher<zenith_msgs_msg_dds__Image_> images(
      peer_, dds::RosTopicName(ns_, messages::topics::kImage), dds::QosProfile::kImage);
  ASSERT_TRUE(WaitUntil([&] { return images.Matched() > 0; }));
  std::vector<std::uint8_t> pixels(100, 0);
  zenith_msgs_msg_dds__Image_ image{};
  image.header.frame_id = const_cast<char*>("camera");
  image.width = 640, image.height = 480, image.bits_per_pixel = 8;  // but only 100 bytes
  image.data._buffer = pixels.data();
  image.data._length = image.data._maximum = 100;
  ASSERT_TRUE(WaitUntil([&] {
    images.Write(image);  // best effort: may need more than one
    return Count(localizer->Status(), "bad_samples") > 0;
  })) << localizer->Status().ToText();
  EXPECT_TRUE(Has(localizer->Status(), "last_error", "100 bytes of data for 640x480x8 bit"))
      << localizer->Status().ToText();
  EXPECT_EQ(localizer->state(), runtime::State::kActive);
}

TEST_F(ComponentsUnderGarbage, MapperRefusesMalformedObservations) {
  const std::string map_file = ::testing::TempDir() + "/garbage_map_" + std::to_string(::getpid());
  auto mapper = Make("zenith::MapperComponent",
                     "{map_file: " + map_file + ", calibration: " + kCalibration + "}");
  dds::Publisher<zenith_msgs_msg_dds__LandmarkObservations_> observations(
      peer_, dds::RosTopicName(ns_, messages::topics::kObservations), dds::QosProfile::kState);
  ASSERT_TRUE(WaitUntil([&] { return observations.Matched() > 0; }));
  detect::Detection d;
  d.id = 2;
  d.type = "default";
  d.dots = {{99, {1.0, 2.0}}, {0, {NAN, 1.0}}, {3, {2.0, 2.0}}};
  messages::ObservationsMessage message({d}, 0, 1, "camera");
  observations.Write(message.get());
  ASSERT_TRUE(WaitUntil([&] { return Count(mapper->Status(), "bad_samples") == 1; }))
      << mapper->Status().ToText();
  EXPECT_TRUE(Has(mapper->Status(), "last_error", "cell 99 > 15")) << mapper->Status().ToText();
  // 100,000 plausible observations in one message: refused by their count.
  detect::Detection plausible;
  plausible.id = 2;
  plausible.type = "default";
  for (int cell : {0, 3, 12}) plausible.dots.push_back({cell, {100.0 + cell, 100.0}});
  messages::ObservationsMessage flood(std::vector<detect::Detection>(100000, plausible), 0, 2,
                                      "camera");
  observations.Write(flood.get());
  ASSERT_TRUE(WaitUntil([&] { return Count(mapper->Status(), "bad_samples") == 2; }))
      << mapper->Status().ToText();
  EXPECT_TRUE(
      Has(mapper->Status(), "last_error", "100000 landmarks, more than the 256 a frame may hold"))
      << mapper->Status().ToText();
  EXPECT_EQ(mapper->state(), runtime::State::kActive);
}

// A robot standing still at 30 Hz repeats one frame: the mapper keeps it once and counts
// the rest; a frame whose landmarks moved two pitches is kept again.
TEST_F(ComponentsUnderGarbage, MapperKeepsKeyframesAndCountsTheRest) {
  const std::string map_file = ::testing::TempDir() + "/keyframe_map_" + std::to_string(::getpid());
  auto mapper =
      Make("zenith::MapperComponent", "{map_file: " + map_file + ", calibration: " + kCalibration +
                                          ", rebuild_every: 1000000}");
  dds::Publisher<zenith_msgs_msg_dds__LandmarkObservations_> observations(
      peer_, dds::RosTopicName(ns_, messages::topics::kObservations), dds::QosProfile::kState);
  ASSERT_TRUE(WaitUntil([&] { return observations.Matched() > 0; }));
  const auto seen_at = [](double x_px) {
    detect::Detection d;
    d.id = 2;
    d.type = "default";
    d.pitch_px = 8.0;
    d.center_px = {x_px, 240.0};
    for (int cell : {0, 3, 15}) d.dots.push_back({cell, {x_px + cell, 240.0 + cell}});
    return d;
  };
  // The robot's rig is the calibration file's only after its own camera_info was awaited
  // (3 s): frames before count as without camera.
  ASSERT_TRUE(WaitUntil([&] {
    messages::ObservationsMessage m({seen_at(100.0)}, 0, 1, "camera");
    observations.Write(m.get());
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    return Count(mapper->Status(), "frames_kept") == 1;
  })) << mapper->Status().ToText();
  const auto before = Count(mapper->Status(), "frames_received");
  for (int i = 0; i < 50; ++i) {
    messages::ObservationsMessage m({seen_at(100.0)}, 0, 2 + i, "camera");
    observations.Write(m.get());
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_TRUE(WaitUntil([&] { return Count(mapper->Status(), "frames_received") == before + 50; }))
      << mapper->Status().ToText();
  EXPECT_EQ(Count(mapper->Status(), "frames_kept"), 1) << mapper->Status().ToText();
  EXPECT_GE(Count(mapper->Status(), "frames_redundant"), 50) << mapper->Status().ToText();
  messages::ObservationsMessage moved({seen_at(117.0)}, 0, 100, "camera");  // 17 px > 2 pitches
  observations.Write(moved.get());
  EXPECT_TRUE(WaitUntil([&] { return Count(mapper->Status(), "frames_kept") == 2; }))
      << mapper->Status().ToText();
  EXPECT_EQ(mapper->state(), runtime::State::kActive);
}

// The mapper takes each robot's camera from its camera_info and its mount from tf_static;
// a robot with neither (and no calibration file) has its frames counted, not mapped; a
// mount that is no rotation is refused with a reason.
TEST_F(ComponentsUnderGarbage, MapperTakesEachRobotsCameraAndMount) {
  const std::string map_file = ::testing::TempDir() + "/rig_map_" + std::to_string(::getpid());
  auto mapper = Make("zenith::MapperComponent", "{map_file: " + map_file + "}");
  dds::Publisher<zenith_msgs_msg_dds__LandmarkObservations_> observations(
      peer_, dds::RosTopicName(ns_, messages::topics::kObservations), dds::QosProfile::kState);
  ASSERT_TRUE(WaitUntil([&] { return observations.Matched() > 0; }));
  detect::Detection d;
  d.id = 2;
  d.type = "default";
  d.dots = {{0, {1.0, 2.0}}, {3, {2.0, 2.0}}, {15, {2.0, 3.0}}};
  messages::ObservationsMessage message({d}, 0, 1, "camera");
  observations.Write(message.get());
  ASSERT_TRUE(WaitUntil([&] { return Count(mapper->Status(), "frames_without_camera") == 1; }))
      << mapper->Status().ToText();

  dds::Publisher<sensor_msgs_msg_dds__CameraInfo_> infos(
      peer_, dds::RosTopicName(ns_, messages::topics::kCameraInfo), dds::QosProfile::kLatched);
  dds::Publisher<tf2_msgs_msg_dds__TFMessage_> mounts(
      peer_, dds::RosTopicName(ns_, messages::topics::kTfStatic), dds::QosProfile::kLatched);
  messages::CameraInfoMessage info(MakeIdealCamera(800, 600, 420.0), 800, 600, 0, "camera");
  infos.Write(info.get());
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
  mount.translation() = Eigen::Vector3d(0.1, 0, 0.4);
  messages::TfMessage bad(mount, 0, "base_link", "camera");
  auto bad_sample = bad.get();
  auto transform = bad_sample.transforms._buffer[0];
  transform.transform.rotation.w = 2.0;  // not a rotation
  bad_sample.transforms._buffer = &transform;
  mounts.Write(bad_sample);
  ASSERT_TRUE(WaitUntil([&] {
    return Has(mapper->Status(), "last_error", "rotation quaternion of length 2");
  })) << mapper->Status().ToText();
  messages::TfMessage good(mount, 0, "base_link", "camera");
  mounts.Write(good.get());
  ASSERT_TRUE(WaitUntil([&] {
    const runtime::StatusReport status = mapper->Status();
    return Count(status, "robots") == 1 && Count(status, "robots_with_camera_info") == 1 &&
           Count(status, "robots_with_tf_static") == 1;
  })) << mapper->Status().ToText();
  EXPECT_EQ(Count(mapper->Status(), "bad_samples"), 1) << mapper->Status().ToText();
  EXPECT_EQ(mapper->state(), runtime::State::kActive);
}

TEST_F(ComponentsUnderGarbage, CalibrationAnswersGarbageRequestsWithReasons) {
  auto calibration = Make("zenith::CalibrationComponent", "{output_file: /nonexistent/c.yaml}");
  dds::Publisher<zenith_msgs_msg_dds__CalibrationRequest_> requests(
      peer_, dds::RosTopicName(ns_, messages::topics::kCalibrationRequest),
      dds::QosProfile::kCommand);
  dds::Subscriber<zenith_msgs_msg_dds__CalibrationResult_> results(
      peer_, dds::RosTopicName(ns_, messages::topics::kCalibrationResult),
      dds::QosProfile::kCommand);
  ASSERT_TRUE(WaitUntil([&] { return requests.Matched() > 0 && results.Matched() > 0; }));
  const auto ask = [&](std::uint64_t id, const char* command, const char* pattern, int rows,
                       double square_m, int views) {
    zenith_msgs_msg_dds__CalibrationRequest_ r{};
    r.header.frame_id = const_cast<char*>("");
    r.request_id = id;
    r.command = const_cast<char*>(command);
    r.pattern = const_cast<char*>(pattern);
    r.rows = static_cast<std::uint16_t>(rows);
    r.cols = 9;
    r.square_m = square_m;
    r.views = static_cast<std::uint16_t>(views);
    requests.Write(r);
    std::string error = "(no answer)";
    WaitUntil([&] {
      results.Wait(std::chrono::milliseconds(50));
      bool got = false;
      results.TakeEach(
          [&](const zenith_msgs_msg_dds__CalibrationResult_& m, const dds_sample_info_t&) {
            if (m.request_id != id) return;
            got = true;
            error = m.ok ? "" : m.error;
          });
      return got;
    });
    return error;
  };
  EXPECT_NE(
      ask(1, "\x01\xff garbage", "", 0, 0, 0).find("expected start, capture, finish or cancel"),
      std::string::npos);
  EXPECT_NE(ask(2, "start", "chessboard", 0, 0.025, 0).find("rows"), std::string::npos);
  EXPECT_NE(ask(3, "start", "chessboard", 6, -1.0, 0).find("square"), std::string::npos);
  EXPECT_NE(ask(4, "start", "chessboard", 6, 0.025, 2).find("views"), std::string::npos);
  EXPECT_NE(ask(5, "capture", "", 0, 0, 0).find("no calibration session"), std::string::npos);
  EXPECT_EQ(ask(6, "start", "chessboard", 6, 0.025, 0), "");
  EXPECT_NE(ask(7, "start", "chessboard", 6, 0.025, 0).find("is running"), std::string::npos);
  EXPECT_NE(ask(8, "finish", "", 0, 0, 0).find("three"), std::string::npos);
  EXPECT_EQ(calibration->state(), runtime::State::kActive);
}

// A flood of requests: each one is answered, or counted as lost in the status; none goes
// without a trace.
TEST_F(ComponentsUnderGarbage, CalibrationAnswersOrCountsEveryRequestOfAFlood) {
  auto calibration = Make("zenith::CalibrationComponent", "{output_file: /nonexistent/c.yaml}");
  dds::Publisher<zenith_msgs_msg_dds__CalibrationRequest_> requests(
      peer_, dds::RosTopicName(ns_, messages::topics::kCalibrationRequest),
      dds::QosProfile::kCommand);
  ASSERT_TRUE(WaitUntil([&] { return requests.Matched() > 0; }));
  constexpr int kRequests = 5000;
  for (int i = 0; i < kRequests; ++i) {
    zenith_msgs_msg_dds__CalibrationRequest_ r{};
    r.header.frame_id = const_cast<char*>("");
    r.request_id = static_cast<std::uint64_t>(i + 1);
    r.command = const_cast<char*>("capture");  // no session: answered with a refusal
    r.pattern = const_cast<char*>("");
    requests.Write(r);
  }
  const auto counts = [&] {
    const runtime::StatusReport status = calibration->Status();
    return std::make_pair(Count(status, "requests_rejected"), Count(status, "requests_lost"));
  };
  EXPECT_TRUE(WaitUntil([&] {
    const auto [rejected, lost] = counts();
    return rejected + lost == kRequests;
  })) << calibration->Status().ToText();
  const auto [rejected, lost] = counts();
  std::printf("figure: %d requests written at once: %lld answered, %lld counted lost\n", kRequests,
              rejected, lost);
}

// The predicted search runs in the component: frames of a 110-degree lens whose faint
// corner landmarks detection misses give landmarks found at their predicted cells, counted
// in the status; with predicted_search off, none.
TEST_F(ComponentsUnderGarbage, LocalizerFindsMissedLandmarksWithThePredictedSearch) {
  const sim::Scenario scenario = sim::MakeScenario("rational_110", 12, 7);
  const std::string stem = ::testing::TempDir() + "/predicted_" + std::to_string(::getpid());
  SaveLandmarkMap(scenario.scene.map, stem + "_map.yaml");
  SaveCameraInfo(scenario.camera, stem + "_camera.yaml");
  auto frames = context_.channels->Get<camera::Frame>("frames");
  std::int64_t found[2] = {0, 0};
  for (bool search : {true, false}) {
    auto localizer =
        Make("zenith::LocalizerComponent", "{calibration: " + stem + "_camera.yaml, map: " + stem +
                                               "_map.yaml, robot: " ZENITH_SOURCE_DIR
                                               "/config/robots/default.yaml"
                                               ", predicted_search: " +
                                               (search ? "true" : "false") + "}");
    std::uint64_t sequence = 0;
    for (const auto& f : scenario.frames) {
      auto frame = std::make_shared<camera::Frame>();
      frame->image = sim::Render(scenario.scene, scenario.camera, f.T_world_camera, f.render).image;
      frame->sequence = sequence++;
      frames->Publish(frame);
      // One at a time: the channel keeps the newest frame only.
      ASSERT_TRUE(WaitUntil([&] {
        return Count(localizer->Status(), "frames") == static_cast<long long>(sequence);
      })) << localizer->Status().ToText();
    }
    found[search ? 0 : 1] = Count(localizer->Status(), "predicted_landmarks");
  }
  std::remove((stem + "_map.yaml").c_str());
  std::remove((stem + "_camera.yaml").c_str());
  std::printf("figure: 12 frames of rational_110: %lld landmarks found by the predicted search\n",
              static_cast<long long>(found[0]));
  EXPECT_GT(found[0], 0);
  EXPECT_EQ(found[1], 0);
}

// On request the localizer publishes the commissioning overlay as a ROS 2 image (bgr8,
// twice the frame's size) and as its JPEG, with the landmark found drawn in; without the
// request, nothing; with the request but no reader, nothing drawn.
TEST_F(ComponentsUnderGarbage, LocalizerPublishesTheDebugOverlayOnRequest) {
  auto frames = context_.channels->Get<camera::Frame>("frames");
  const auto frame = Frame();
  {
    dds::Subscriber<sensor_msgs_msg_dds__Image_> overlays(
        peer_, dds::RosTopicName(ns_, messages::topics::kDebugImage), dds::QosProfile::kImage);
    auto quiet = MakeLocalizer();
    for (int i = 0; i < 20; ++i) {
      frames->Publish(frame);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    EXPECT_EQ(overlays.Matched(), 0u);  // no writer at all
  }
  // Green somewhere: a found landmark's dots (B, G, R = 0, 255, 0, anti-aliased).
  const auto has_green = [](const unsigned char* bgr, std::size_t n) {
    for (std::size_t i = 0; i + 2 < n; i += 3)
      if (bgr[i] < 90 && bgr[i + 1] > 200 && bgr[i + 2] < 90) return true;
    return false;
  };
  auto localizer = MakeLocalizer(", debug_image_rate_hz: 10.0");
  for (int i = 0; i < 20; ++i) {
    frames->Publish(frame);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(WaitUntil([&] { return Count(localizer->Status(), "frames") == 20; }))
      << localizer->Status().ToText();
  EXPECT_EQ(Count(localizer->Status(), "debug_images"), 0);  // nobody reads: nothing drawn
  {
    dds::Subscriber<sensor_msgs_msg_dds__Image_> overlays(
        peer_, dds::RosTopicName(ns_, messages::topics::kDebugImage), dds::QosProfile::kImage);
    ASSERT_TRUE(WaitUntil([&] { return overlays.Matched() > 0; }));
    int received = 0;
    ASSERT_TRUE(WaitUntil([&] {
      frames->Publish(frame);
      overlays.Wait(std::chrono::milliseconds(100));
      overlays.TakeEach([&](const sensor_msgs_msg_dds__Image_& m, const dds_sample_info_t&) {
        EXPECT_STREQ(m.encoding, "bgr8");
        EXPECT_EQ(m.width, 2u * static_cast<unsigned>(frame->image.cols));
        EXPECT_EQ(m.height, 2u * static_cast<unsigned>(frame->image.rows));
        EXPECT_EQ(m.step, 3 * m.width);
        ASSERT_EQ(m.data._length, std::size_t{m.step} * m.height);
        EXPECT_TRUE(has_green(m.data._buffer, m.data._length));
        ++received;
      });
      return received > 0;
    }));
  }
  dds::Subscriber<sensor_msgs_msg_dds__CompressedImage_> jpegs(
      peer_, dds::RosTopicName(ns_, messages::topics::kDebugImageCompressed),
      dds::QosProfile::kImage);
  ASSERT_TRUE(WaitUntil([&] { return jpegs.Matched() > 0; }));
  std::size_t jpeg_bytes = 0;
  ASSERT_TRUE(WaitUntil([&] {
    frames->Publish(frame);
    jpegs.Wait(std::chrono::milliseconds(100));
    jpegs.TakeEach([&](const sensor_msgs_msg_dds__CompressedImage_& m, const dds_sample_info_t&) {
      const std::string jpeg = messages::RosCompressedJpeg(m);
      const cv::Mat decoded =
          cv::imdecode(std::vector<unsigned char>(jpeg.begin(), jpeg.end()), cv::IMREAD_COLOR);
      ASSERT_EQ(decoded.cols, 2 * frame->image.cols);
      ASSERT_EQ(decoded.rows, 2 * frame->image.rows);
      EXPECT_TRUE(has_green(decoded.data, decoded.total() * 3));
      jpeg_bytes = jpeg.size();
    });
    return jpeg_bytes > 0;
  }));
  const std::size_t raw_bytes = 4u * 3u * frame->image.total();
  std::printf("figure: overlay %zu bytes raw, %zu as JPEG (%.0fx smaller)\n", raw_bytes, jpeg_bytes,
              static_cast<double>(raw_bytes) / jpeg_bytes);
  EXPECT_LT(jpeg_bytes * 10, raw_bytes);
  EXPECT_EQ(localizer->state(), runtime::State::kActive);
}

// What ROS 2 tools expect of a camera robot: camera/image_raw (sensor-data QoS by default,
// reliable when asked) with camera/camera_info of the same stamp and frame, the camera
// model's values in it, and camera_info for a late joiner.
TEST_F(ComponentsUnderGarbage, CameraPublishesRosImagesWithCameraInfo) {
  const std::string wide = ZENITH_SOURCE_DIR "/config/calibration/sim_800x600_wide.yaml";
  const std::string params = "{source: sim, map: " + kMap + ", calibration: " + wide +
                             ", frame_rate_hz: 20.0, repeat: true, ros_image_rate_hz: 10.0";
  dds::Subscriber<sensor_msgs_msg_dds__Image_> images(
      peer_, dds::RosTopicName(ns_, messages::topics::kRosImage), dds::QosProfile::kSensorData);
  dds::Subscriber<sensor_msgs_msg_dds__Image_> reliable_images(
      peer_, dds::RosTopicName(ns_, messages::topics::kRosImage),
      dds::QosProfile::kSensorDataReliable);
  {
    auto off = Make("zenith::CameraComponent", params + ", ros_image_rate_hz: 0.0}");
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    EXPECT_EQ(images.Matched(), 0u);  // rate 0: no writer
  }
  auto camera = Make("zenith::CameraComponent", params + "}");
  ASSERT_TRUE(WaitUntil([&] { return images.Matched() > 0; }));
  EXPECT_EQ(reliable_images.Matched(), 0u);  // best effort does not serve a reliable reader
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  // Joined late: the latest camera_info all the same (transient-local).
  dds::Subscriber<sensor_msgs_msg_dds__CameraInfo_> infos(
      peer_, dds::RosTopicName(ns_, messages::topics::kCameraInfo), dds::QosProfile::kLatched);
  std::set<std::int64_t> image_stamps, info_stamps;
  ASSERT_TRUE(WaitUntil([&] {
    images.Wait(std::chrono::milliseconds(50));
    images.TakeEach([&](const sensor_msgs_msg_dds__Image_& m, const dds_sample_info_t&) {
      EXPECT_STREQ(m.encoding, "mono8");
      EXPECT_EQ(m.width, 800u);
      EXPECT_EQ(m.height, 600u);
      EXPECT_EQ(m.step, 800u);
      EXPECT_EQ(m.data._length, 800u * 600u);
      EXPECT_STREQ(m.header.frame_id, "camera");
      image_stamps.insert(messages::FromStamp(m.header.stamp));
    });
    infos.TakeEach([&](const sensor_msgs_msg_dds__CameraInfo_& m, const dds_sample_info_t&) {
      EXPECT_EQ(m.width, 800u);
      EXPECT_EQ(m.height, 600u);
      EXPECT_STREQ(m.distortion_model, "plumb_bob");
      EXPECT_DOUBLE_EQ(m.k[0], 420.0);
      EXPECT_DOUBLE_EQ(m.k[2], 401.2);
      EXPECT_DOUBLE_EQ(m.k[4], 421.5);
      EXPECT_DOUBLE_EQ(m.p[0], 420.0);
      EXPECT_DOUBLE_EQ(m.p[10], 1.0);
      ASSERT_EQ(m.d._length, 5u);
      EXPECT_DOUBLE_EQ(m.d._buffer[0], -0.12);
      EXPECT_STREQ(m.header.frame_id, "camera");
      info_stamps.insert(messages::FromStamp(m.header.stamp));
    });
    if (info_stamps.empty() || image_stamps.size() < 3) return false;
    for (const auto stamp : image_stamps)
      if (info_stamps.count(stamp)) return true;  // a pair of the same stamp
    return false;
  }));
  camera.reset();
  auto reliable = Make("zenith::CameraComponent", params + ", ros_image_reliable: true}");
  EXPECT_TRUE(WaitUntil([&] { return reliable_images.Matched() > 0; }));
  int received = 0;
  EXPECT_TRUE(WaitUntil([&] {
    reliable_images.Wait(std::chrono::milliseconds(50));
    reliable_images.TakeEach(
        [&](const sensor_msgs_msg_dds__Image_&, const dds_sample_info_t&) { ++received; });
    return received >= 3;
  }));
}

// The ROS 2 graph: a container's components are nodes in ros_discovery_info, each with
// the gids of its own readers and writers; the participant is named and carries ROS 2's
// USER_DATA.
TEST_F(ComponentsUnderGarbage, ContainerListsItsComponentsAsRosNodes) {
  const std::string launch_yaml =
      "container: {name: graph_test, domain_id: " + std::to_string(domain_) +
      ", namespace: " + ns_ +
      ", dds_config: " ZENITH_SOURCE_DIR
      "/config/cyclonedds-loopback.xml}\n"
      "libraries: [zenith_components]\n"
      "components:\n"
      "  - {type: zenith::CameraComponent, name: camera, parameters: {source: sim, map: " +
      kMap +
      ", repeat: true}}\n"
      "  - {type: zenith::LocalizerComponent, name: localizer, parameters: {calibration: " +
      kCalibration + ", map: " + kMap + "}}\n";
  runtime::Container container(runtime::ParseLaunchFile(launch_yaml, "graph_test.yaml", ""),
                               {ZENITH_COMPONENTS_DIR});
  container.Load();
  ASSERT_TRUE(container.Start().empty());
  // The localizer's pose writer, as a reader on the other side sees it.
  dds::Subscriber<zenith_msgs_msg_dds__Pose_> poses(
      peer_, dds::RosTopicName(ns_, messages::topics::kPose), dds::QosProfile::kState);
  dds::Subscriber<rmw_dds_common_msg_dds__ParticipantEntitiesInfo_> graph(
      peer_, dds::kRosDiscoveryTopic, dds::QosProfile::kLatched);
  ASSERT_TRUE(WaitUntil([&] { return poses.Matched() > 0; }));
  dds_instance_handle_t handle = 0;
  ASSERT_EQ(dds_get_matched_publications(poses.reader().get(), &handle, 1), 1);
  dds_builtintopic_endpoint_t* pose_writer =
      dds_get_matched_publication_data(poses.reader().get(), handle);
  ASSERT_NE(pose_writer, nullptr);
  const auto has = [](const dds_sequence_rmw_dds_common_msg_dds__Gid_& seq,
                      const dds_guid_t& guid) {
    for (std::uint32_t i = 0; i < seq._length; ++i)
      if (std::memcmp(seq._buffer[i].data, guid.v, 16) == 0) return true;
    return false;
  };
  dds_guid_t pose_guid;
  std::memcpy(&pose_guid, &pose_writer->key, sizeof pose_guid);
  dds_guid_t participant_guid;
  std::memcpy(&participant_guid, &pose_writer->participant_key, sizeof participant_guid);
  dds_builtintopic_free_endpoint(pose_writer);
  bool checked = false;
  ASSERT_TRUE(WaitUntil([&] {
    graph.Wait(std::chrono::milliseconds(50));
    graph.TakeEach(
        [&](const rmw_dds_common_msg_dds__ParticipantEntitiesInfo_& m, const dds_sample_info_t&) {
          if (std::memcmp(m.gid.data, participant_guid.v, 16) != 0) return;  // another participant
          std::map<std::string, const rmw_dds_common_msg_dds__NodeEntitiesInfo_*> nodes;
          for (std::uint32_t i = 0; i < m.node_entities_info_seq._length; ++i) {
            const auto& n = m.node_entities_info_seq._buffer[i];
            EXPECT_EQ(std::string(n.node_namespace), "/" + ns_);
            nodes[n.node_name] = &n;
          }
          if (!nodes.count("camera") || !nodes.count("localizer")) return;
          if (!has(nodes["localizer"]->writer_gid_seq, pose_guid)) return;  // not yet
          EXPECT_FALSE(has(nodes["camera"]->writer_gid_seq, pose_guid));
          EXPECT_GE(nodes["localizer"]->reader_gid_seq._length, 2u);  // the map, the lifecycle
          EXPECT_GE(nodes["camera"]->writer_gid_seq._length, 3u);     // images, truth, states
          checked = true;
        });
    return checked;
  }));
  // The participant: named after the container, with ROS 2's enclave in USER_DATA.
  dds_entity_t participants =
      dds_create_reader(peer_.get(), DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, nullptr, nullptr);
  ASSERT_GT(participants, 0);
  bool named = false;
  ASSERT_TRUE(WaitUntil([&] {
    void* samples[8] = {};
    dds_sample_info_t infos[8];
    const int n = dds_read(participants, samples, infos, 8, 8);
    for (int i = 0; i < n; ++i) {
      const auto* p = static_cast<const dds_builtintopic_participant_t*>(samples[i]);
      if (std::memcmp(&p->key, &participant_guid, sizeof participant_guid) != 0) continue;
      char* name = nullptr;
      void* user_data = nullptr;
      size_t size = 0;
      if (dds_qget_entity_name(p->qos, &name)) {
        EXPECT_STREQ(name, "graph_test");
        dds_free(name);
        named = true;
      }
      if (dds_qget_userdata(p->qos, &user_data, &size)) {
        EXPECT_EQ(std::string(static_cast<const char*>(user_data), size), "enclave=/;");
        dds_free(user_data);
      } else {
        ADD_FAILURE() << "no USER_DATA on the container's participant";
      }
    }
    if (n > 0) dds_return_loan(participants, samples, n);
    return named;
  }));
  dds_delete(participants);
}

// A ROS 2 camera driver feeds the camera component (source: ros2): simulator frames sent
// as bgr8 sensor_msgs/Image with sensor-data QoS become poses within the simulator's
// tolerance, stamped with the images' stamps; samples of an unknown encoding or a wrong
// size are counted, and the component keeps working.
TEST_F(ComponentsUnderGarbage, CameraTakesImagesFromARos2Driver) {
  dds::Publisher<sensor_msgs_msg_dds__Image_> driver(
      peer_, dds::RosTopicName(ns_, "driver/image_raw"), dds::QosProfile::kSensorData);
  dds::Subscriber<zenith_msgs_msg_dds__Pose_> poses(
      peer_, dds::RosTopicName(ns_, messages::topics::kPose), dds::QosProfile::kState);
  auto camera = Make("zenith::CameraComponent",
                     "{source: ros2, ros_input_topic: driver/image_raw, ros_image_rate_hz: 5.0}");
  auto localizer = MakeLocalizer();
  ASSERT_TRUE(WaitUntil([&] { return driver.Matched() > 0 && poses.Matched() > 0; }));
  camera::SimulatedCameraOptions o;
  o.scene.map = LoadLandmarkMap(kMap);
  o.camera = LoadCameraInfo(kCalibration);
  for (int i = 0; i < 40; ++i) o.trajectory.push_back({0.2 + 0.03 * i, 1.5, 1.4, 0.1 * i});
  camera::SimulatedCamera source(o);
  std::map<std::int64_t, Eigen::Vector2d> truth_by_stamp;
  std::vector<double> errors_mm;
  std::int64_t stamp = 1'700'000'000'000'000'000;
  while (auto frame = source.Next()) {
    cv::Mat bgr;
    cv::cvtColor(frame->image, bgr, cv::COLOR_GRAY2BGR);
    stamp += 33'000'000;
    truth_by_stamp[stamp] = frame->T_world_base_truth->translation().head<2>();
    messages::RosImageMessage image(bgr, stamp, "camera");
    driver.Write(image.get());
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    poses.TakeEach([&](const zenith_msgs_msg_dds__Pose_& m, const dds_sample_info_t&) {
      const auto it = truth_by_stamp.find(messages::FromStamp(m.header.stamp));
      ASSERT_NE(it, truth_by_stamp.end()) << "a pose not stamped with its image's stamp";
      errors_mm.push_back(1e3 * (Eigen::Vector2d(m.x, m.y) - it->second).norm());
    });
  }
  WaitUntil([&] {
    poses.TakeEach([&](const zenith_msgs_msg_dds__Pose_& m, const dds_sample_info_t&) {
      const auto it = truth_by_stamp.find(messages::FromStamp(m.header.stamp));
      if (it != truth_by_stamp.end())
        errors_mm.push_back(1e3 * (Eigen::Vector2d(m.x, m.y) - it->second).norm());
    });
    return errors_mm.size() >= 30;
  });
  ASSERT_GE(errors_mm.size(), 30u) << camera->Status().ToText() << "\n"
                                   << localizer->Status().ToText();
  std::sort(errors_mm.begin(), errors_mm.end());
  EXPECT_LE(errors_mm[errors_mm.size() * 95 / 100], 5.0);  // as the simulator's own frames
  // Garbage from the driver: an encoding we do not read, a step that does not fit.
  cv::Mat grey(480, 640, CV_8UC1, cv::Scalar(10));
  messages::RosImageMessage yuv(grey, stamp + 1, "camera");
  auto bad_encoding = yuv.get();
  bad_encoding.encoding = const_cast<char*>("yuv422");
  driver.Write(bad_encoding);
  auto bad_step = yuv.get();
  bad_step.step = 600;
  driver.Write(bad_step);
  EXPECT_TRUE(WaitUntil([&] { return Count(camera->Status(), "unreadable") == 2; }))
      << camera->Status().ToText();
  EXPECT_EQ(camera->state(), runtime::State::kActive);
  // Nothing of ours on the driver's topics (no loop back into ourselves).
  dds::Subscriber<sensor_msgs_msg_dds__Image_> ours(
      peer_, dds::RosTopicName(ns_, messages::topics::kRosImage), dds::QosProfile::kSensorData);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(ours.Matched(), 0);
}

// Map samples that pass the wire's types but not the map's limits: each refused with the
// field named.
TEST(MapSample, RefusesValuesOutsideTheStatedLimits) {
  const LandmarkMap good = LoadLandmarkMap(kMap);
  const auto refused = [&](const std::function<void(zenith_msgs_msg_dds__LandmarkMap_&)>& change,
                           const std::string& words) {
    messages::MapMessage message(good, "site", 3, 0);
    zenith_msgs_msg_dds__LandmarkMap_ sample = message.get();  // shares the message's buffers
    change(sample);
    try {
      messages::ParseMap(sample);
      ADD_FAILURE() << "accepted; expected: " << words;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  refused([](auto& m) { m.landmarks._buffer[0].std_xy_m = std::nan(""); },
          "std_xy_m must be a finite number >= 0");
  refused([](auto& m) { m.landmarks._buffer[0].std_yaw_rad = INFINITY; },
          "std_yaw_rad must be a finite number >= 0");
  refused([](auto& m) { m.landmarks._buffer[0].observations = -5; }, "observations must be >= 0");
  refused([](auto& m) { m.landmark_types._buffer[0].pitch_m = 1e6; },
          "pitch_m must be between 0.002 and 0.5 metres");
  refused([](auto& m) { m.landmarks._buffer[0].x = 1e9; }, "position beyond 10 km");
  static char empty[] = "";
  refused(
      [](auto& m) {
        m.landmark_types._buffer[0].name = empty;
        for (std::uint32_t i = 0; i < m.landmarks._length; ++i) m.landmarks._buffer[i].type = empty;
      },
      "landmark type name '': expected 1 to 64 letters");
  // The wire's "unknown" (negative deviations, observations -1) stays unknown.
  messages::MapMessage message(good, "site", 3, 0);
  zenith_msgs_msg_dds__LandmarkMap_ sample = message.get();
  sample.landmarks._buffer[0].std_xy_m = -1.0;
  sample.landmarks._buffer[0].observations = -1;
  const LandmarkMap parsed = messages::ParseMap(sample);
  EXPECT_FALSE(parsed.landmarks[0].std_xy_m.has_value());
  EXPECT_FALSE(parsed.landmarks[0].observations.has_value());
}

TEST(CalibrationBoard, RefusesAbsurdSizes) {
  calib::Board board;
  board.rows = board.cols = 65535;
  std::string why;
  EXPECT_FALSE(board.IsValid(&why));
  EXPECT_EQ(why, "the board may have at most 64 rows and 64 columns");
  board.rows = 6, board.cols = 9, board.square_m = 1e6;
  EXPECT_FALSE(board.IsValid(&why));
  board.square_m = 0.025;
  EXPECT_TRUE(board.IsValid(&why)) << why;
}

TEST(RosImageMessage, ParsesTheEncodingsOfRos2Drivers) {
  cv::Mat grey(6, 8, CV_8UC1);
  cv::randu(grey, 0, 255);
  cv::Mat bgr, rgb;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  cv::cvtColor(grey, rgb, cv::COLOR_GRAY2RGB);
  for (const cv::Mat& image : {grey, bgr}) {
    messages::RosImageMessage m(image, 1, "camera");
    EXPECT_EQ(cv::norm(messages::ParseRosImage(m.get()), grey, cv::NORM_INF), 0.0);
  }
  messages::RosImageMessage as_rgb(rgb, 1, "camera");
  auto rgb_sample = as_rgb.get();
  rgb_sample.encoding = const_cast<char*>("rgb8");
  EXPECT_LE(cv::norm(messages::ParseRosImage(rgb_sample), grey, cv::NORM_INF), 1.0);
  // mono16, big-endian: swapped on the way in.
  cv::Mat deep(2, 3, CV_16UC1, cv::Scalar(0x0102));
  messages::RosImageMessage sixteen(deep, 1, "camera");
  auto big = sixteen.get();
  big.is_bigendian = 1;
  EXPECT_EQ(messages::ParseRosImage(big).at<std::uint16_t>(0, 0), 0x0201);
  EXPECT_EQ(messages::ParseRosImage(sixteen.get()).at<std::uint16_t>(1, 2), 0x0102);
  // Bayer: a flat grey mosaic stays flat.
  cv::Mat mosaic(8, 8, CV_8UC1, cv::Scalar(100));
  messages::RosImageMessage bayer(mosaic, 1, "camera");
  auto bayer_sample = bayer.get();
  bayer_sample.encoding = const_cast<char*>("bayer_rggb8");
  EXPECT_NEAR(cv::mean(messages::ParseRosImage(bayer_sample))[0], 100.0, 1.0);
  // A row stride with padding is honoured.
  std::vector<std::uint8_t> padded(4 * 10, 7);
  sensor_msgs_msg_dds__Image_ strided = messages::RosImageMessage(grey, 1, "camera").get();
  strided.width = 8;
  strided.height = 4;
  strided.step = 10;
  strided.data._buffer = padded.data();
  strided.data._length = strided.data._maximum = 40;
  const cv::Mat parsed = messages::ParseRosImage(strided);
  EXPECT_EQ(parsed.cols, 8);
  EXPECT_EQ(parsed.at<std::uint8_t>(3, 7), 7);
  strided.data._length = 39;
  EXPECT_THROW(messages::ParseRosImage(strided), InputError);
}

TEST(RosImageMessage, CarriesMono16AndRefusesOtherFormats) {
  cv::Mat deep(4, 6, CV_16UC1, cv::Scalar(1000));
  messages::RosImageMessage message(deep, 5, "camera");
  EXPECT_STREQ(message.get().encoding, "mono16");
  EXPECT_EQ(message.get().step, 12u);
  EXPECT_EQ(message.get().data._length, 48u);
  EXPECT_EQ(message.get().is_bigendian, 0);
  EXPECT_THROW(messages::RosImageMessage(cv::Mat(4, 6, CV_32FC1), 5, "camera"), InputError);
  messages::CameraInfoMessage uncalibrated(std::nullopt, 6, 4, 5, "camera");
  EXPECT_EQ(uncalibrated.get().width, 6u);
  EXPECT_EQ(uncalibrated.get().k[0], 0.0);  // ROS's convention for an uncalibrated camera
  EXPECT_EQ(uncalibrated.get().d._length, 0u);
}

// The overlay for monitors: JPEG in image_transport's format, read back by its bytes; a
// sample that is not JPEG is named, not served.
TEST(RosCompressedImageMessage, CarriesJpegAndRefusesWhatIsNot) {
  cv::Mat bgr(48, 64, CV_8UC3, cv::Scalar(0, 0, 255));
  const messages::RosCompressedImageMessage message(bgr, 85, 7, "camera");
  EXPECT_STREQ(message.get().format, "bgr8; jpeg compressed bgr8");
  EXPECT_STREQ(message.get().header.frame_id, "camera");
  const std::string jpeg = messages::RosCompressedJpeg(message.get());
  ASSERT_EQ(jpeg.size(), message.get().data._length);
  const cv::Mat decoded =
      cv::imdecode(std::vector<unsigned char>(jpeg.begin(), jpeg.end()), cv::IMREAD_COLOR);
  ASSERT_EQ(decoded.size(), bgr.size());
  EXPECT_LE(cv::norm(decoded, bgr, cv::NORM_INF), 8.0);
  EXPECT_STREQ(
      messages::RosCompressedImageMessage(cv::Mat(4, 6, CV_8UC1), 85, 7, "camera").get().format,
      "mono8; jpeg compressed mono8");
  EXPECT_THROW(messages::RosCompressedImageMessage(cv::Mat(4, 6, CV_16UC1), 85, 7, "camera"),
               InputError);
  EXPECT_THROW(messages::RosCompressedImageMessage(bgr, 0, 7, "camera"), InputError);

  auto png = message.get();
  png.format = const_cast<char*>("png");
  EXPECT_THROW(messages::RosCompressedJpeg(png), InputError);
  auto garbage = message.get();
  std::vector<unsigned char> bytes = {0x89, 'P', 'N', 'G', 0, 0};
  garbage.data._buffer = bytes.data();
  garbage.data._length = garbage.data._maximum = static_cast<std::uint32_t>(bytes.size());
  try {
    messages::RosCompressedJpeg(garbage);
    ADD_FAILURE() << "garbage bytes were taken as JPEG";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("6 bytes"), std::string::npos) << e.what();
  }
  auto empty = message.get();
  empty.data._buffer = nullptr;
  empty.data._length = empty.data._maximum = 0;
  EXPECT_THROW(messages::RosCompressedJpeg(empty), InputError);
}

}  // namespace
}  // namespace zenith
