// Real Cyclone DDS participants in two processes on loopback: every type goes to an echo
// peer and back unchanged; a late joiner receives the transient-local map; QoS and topic
// names. Each test run has its own domain id, so runs can go in parallel.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "support/test_domain.hpp"
#include "zenith/dds/types.hpp"

namespace zenith::dds {
namespace {

const std::string kConfig = ZENITH_SOURCE_DIR "/config/cyclonedds-loopback.xml";
const int kDomain = test::LeaseTestDomain();
constexpr auto kDeadline =
    std::chrono::seconds(30);  // a deadline, not a wait: slow machines, sanitizers

bool Eventually(const std::function<bool()>& condition) {
  const auto end = std::chrono::steady_clock::now() + kDeadline;
  while (std::chrono::steady_clock::now() < end) {
    if (condition()) return true;
    dds_sleepfor(DDS_MSECS(5));
  }
  return condition();
}

// Sends `sample` on ping_<name>, waits for the echo on pong_<name>, and passes it on.
template <typename T>
void RoundTrip(const Participant& p, const std::string& ns, const std::string& name, QosProfile qos,
               const T& sample, const std::function<void(const T&)>& check) {
  const Topic<T> ping(p, RosTopicName(ns, "ping_" + name)),
      pong(p, RosTopicName(ns, "pong_" + name));
  Writer<T> writer(p, ping, qos);
  Reader<T> reader(p, pong, qos);
  ASSERT_TRUE(Eventually([&] { return writer.Matched() > 0; }))
      << name << ": the peer's reader never matched";
  // And the peer's echo writer to our reader: a volatile echo written before that match
  // is lost.
  ASSERT_TRUE(Eventually([&] { return reader.Matched() > 0; }))
      << name << ": the peer's writer never matched";
  writer.Write(sample);
  int received = 0;
  const auto end = std::chrono::steady_clock::now() + kDeadline;
  while (received == 0 && std::chrono::steady_clock::now() < end) {
    reader.Wait(std::chrono::milliseconds(100));
    received += reader.TakeEach([&](const T& echoed, const dds_sample_info_t&) { check(echoed); });
  }
  EXPECT_EQ(received, 1) << name;
}

std_msgs_msg_dds__Header_ MakeHeader(const char* frame) {
  std_msgs_msg_dds__Header_ h{};
  h.stamp.sec = 1700000000;
  h.stamp.nanosec = 123456789;
  h.frame_id = const_cast<char*>(frame);
  return h;
}
void ExpectHeader(const std_msgs_msg_dds__Header_& h, const char* frame) {
  EXPECT_EQ(h.stamp.sec, 1700000000);
  EXPECT_EQ(h.stamp.nanosec, 123456789u);
  EXPECT_STREQ(h.frame_id, frame);
}

class Dds : public ::testing::Test {
 protected:
  void SetUp() override {
    ns_ = "test" + std::to_string(::getpid());
    const std::string command = std::string(ZENITH_DDS_PEER) + " " + std::to_string(kDomain) + " " +
                                kConfig + " " + ns_ + " " + std::to_string(kTypes);
    peer_ = ::popen(command.c_str(), "r");
    ASSERT_NE(peer_, nullptr);
    char line[64] = {};
    ASSERT_NE(std::fgets(line, sizeof line, peer_), nullptr) << "the echo peer did not start";
    ASSERT_STREQ(line, "ready\n");
  }
  void TearDown() override {
    if (peer_) peer_status_ = ::pclose(peer_);
  }
  static constexpr int kTypes = 13;
  std::string ns_;
  FILE* peer_ = nullptr;
  int peer_status_ = -1;
};

TEST_F(Dds, EveryTypeRoundTripsThroughAnotherProcess) {
  const Participant p(kDomain, "file://" + kConfig);

  zenith_msgs_msg_dds__Pose_ pose{};
  pose.header = MakeHeader("map");
  pose.child_frame_id = const_cast<char*>("base_link");
  pose.x = 1.25;
  pose.y = -3.5;
  pose.yaw = 0.75;
  pose.roll = 0.01;
  pose.pitch = -0.02;
  pose.tilt_estimated = true;
  for (int i = 0; i < 9; ++i) pose.covariance[i] = 0.1 * i;
  uint16_t used[] = {530, 1094};
  pose.landmarks_used = {2, 2, used, false};
  pose.rms_px = 0.04;
  pose.map_version = 7;
  RoundTrip<zenith_msgs_msg_dds__Pose_>(p, ns_, "pose", QosProfile::kState, pose,
                                        [](const auto& e) {
                                          ExpectHeader(e.header, "map");
                                          EXPECT_STREQ(e.child_frame_id, "base_link");
                                          EXPECT_EQ(e.x, 1.25);
                                          EXPECT_EQ(e.y, -3.5);
                                          EXPECT_EQ(e.yaw, 0.75);
                                          EXPECT_EQ(e.pitch, -0.02);
                                          EXPECT_TRUE(e.tilt_estimated);
                                          EXPECT_EQ(e.covariance[8], 0.8);
                                          ASSERT_EQ(e.landmarks_used._length, 2u);
                                          EXPECT_EQ(e.landmarks_used._buffer[1], 1094);
                                          EXPECT_EQ(e.map_version, 7u);
                                        });

  zenith_msgs_msg_dds__LandmarkType_ types[] = {{const_cast<char*>("led08"), 0.08, 0.01, true}};
  zenith_msgs_msg_dds__Landmark_ marks[] = {
      {530, const_cast<char*>("led08"), 1, 2, 2.8, 0.5, 0, 0, 0.001, 0.0002, 12},
      {1094, const_cast<char*>("led08"), 3, 4, 2.9, -0.5, 0.01, 0.02, -1, -1, -1}};
  zenith_msgs_msg_dds__LandmarkMap_ map{};
  map.header = MakeHeader("map");
  map.version = 3;
  map.reference_id = 530;
  map.landmark_types = {1, 1, types, false};
  map.landmarks = {2, 2, marks, false};
  RoundTrip<zenith_msgs_msg_dds__LandmarkMap_>(
      p, ns_, "map", QosProfile::kCommand, map, [](const auto& e) {
        EXPECT_EQ(e.version, 3u);
        EXPECT_EQ(e.reference_id, 530);
        ASSERT_EQ(e.landmark_types._length, 1u);
        EXPECT_STREQ(e.landmark_types._buffer[0].name, "led08");
        EXPECT_TRUE(e.landmark_types._buffer[0].mirrored);
        ASSERT_EQ(e.landmarks._length, 2u);
        EXPECT_EQ(e.landmarks._buffer[1].id, 1094);
        EXPECT_EQ(e.landmarks._buffer[1].z, 2.9);
        EXPECT_EQ(e.landmarks._buffer[0].observations, 12);
      });

  zenith_msgs_msg_dds__DotObservation_ dots[] = {{0, 10.5, 20.25}, {15, 30.125, 40.0}};
  zenith_msgs_msg_dds__LandmarkObservation_ seen[] = {
      {530, const_cast<char*>("default"), 100, 200, 0.3, 8.5, {2, 2, dots, false}}};
  zenith_msgs_msg_dds__LandmarkObservations_ observations{};
  observations.header = MakeHeader("camera");
  observations.frame_sequence = 99;
  observations.landmarks = {1, 1, seen, false};
  RoundTrip<zenith_msgs_msg_dds__LandmarkObservations_>(
      p, ns_, "observations", QosProfile::kState, observations, [](const auto& e) {
        EXPECT_EQ(e.frame_sequence, 99u);
        ASSERT_EQ(e.landmarks._length, 1u);
        EXPECT_EQ(e.landmarks._buffer[0].pitch_px, 8.5);
        ASSERT_EQ(e.landmarks._buffer[0].dots._length, 2u);
        EXPECT_EQ(e.landmarks._buffer[0].dots._buffer[1].cell, 15);
        EXPECT_EQ(e.landmarks._buffer[0].dots._buffer[1].u, 30.125);
      });

  std::vector<uint8_t> pixels(640 * 480);
  for (std::size_t i = 0; i < pixels.size(); ++i) pixels[i] = static_cast<uint8_t>(i * 7);
  zenith_msgs_msg_dds__Image_ image{};
  image.header = MakeHeader("camera");
  image.sequence_number = 5;
  image.device_time_ns = -3;
  image.width = 640;
  image.height = 480;
  image.bits_per_pixel = 8;
  image.data = {static_cast<uint32_t>(pixels.size()), static_cast<uint32_t>(pixels.size()),
                pixels.data(), false};
  RoundTrip<zenith_msgs_msg_dds__Image_>(
      p, ns_, "image", QosProfile::kCommand, image, [&](const auto& e) {
        EXPECT_EQ(e.width, 640u);
        EXPECT_EQ(e.device_time_ns, -3);
        ASSERT_EQ(e.data._length, pixels.size());
        EXPECT_EQ(std::memcmp(e.data._buffer, pixels.data(), pixels.size()), 0);
      });

  zenith_msgs_msg_dds__CalibrationRequest_ request{};
  request.header = MakeHeader("");
  request.request_id = 42;
  request.command = const_cast<char*>("start");
  request.pattern = const_cast<char*>("chessboard");
  request.rows = 6;
  request.cols = 9;
  request.square_m = 0.025;
  request.views = 20;
  request.k3 = true;
  RoundTrip<zenith_msgs_msg_dds__CalibrationRequest_>(
      p, ns_, "calibration_request", QosProfile::kCommand, request, [](const auto& e) {
        EXPECT_EQ(e.request_id, 42u);
        EXPECT_STREQ(e.pattern, "chessboard");
        EXPECT_EQ(e.cols, 9);
        EXPECT_TRUE(e.k3);
      });

  double d[] = {-0.2, 0.05, 0.001, -0.002, 0.0};
  zenith_msgs_msg_dds__CalibrationResult_ result{};
  result.header = MakeHeader("");
  result.request_id = 42;
  result.ok = false;
  result.error = const_cast<char*>("fewer than 3 views");
  result.d = {5, 5, d, false};
  result.distortion_model = const_cast<char*>("plumb_bob");
  result.calibration_file = const_cast<char*>("/tmp/c.yaml");
  result.k[4] = 400.0;
  RoundTrip<zenith_msgs_msg_dds__CalibrationResult_>(
      p, ns_, "calibration_result", QosProfile::kCommand, result, [](const auto& e) {
        EXPECT_FALSE(e.ok);
        EXPECT_STREQ(e.error, "fewer than 3 views");
        ASSERT_EQ(e.d._length, 5u);
        EXPECT_EQ(e.d._buffer[3], -0.002);
        EXPECT_EQ(e.k[4], 400.0);
      });

  zenith_msgs_msg_dds__LifecycleCommand_ command{};
  command.header = MakeHeader("");
  command.request_id = 8;
  command.component_name = const_cast<char*>("localizer");
  command.transition = const_cast<char*>("activate");
  RoundTrip<zenith_msgs_msg_dds__LifecycleCommand_>(p, ns_, "lifecycle", QosProfile::kCommand,
                                                    command, [](const auto& e) {
                                                      EXPECT_EQ(e.request_id, 8u);
                                                      EXPECT_STREQ(e.transition, "activate");
                                                    });

  zenith_msgs_msg_dds__ComponentState_ state{};
  state.header = MakeHeader("");
  state.component_name = const_cast<char*>("localizer");
  state.state = const_cast<char*>("active");
  state.request_id = 8;
  state.result = const_cast<char*>("success");
  state.message = const_cast<char*>("");
  RoundTrip<zenith_msgs_msg_dds__ComponentState_>(p, ns_, "state", QosProfile::kCommand, state,
                                                  [](const auto& e) {
                                                    EXPECT_STREQ(e.state, "active");
                                                    EXPECT_STREQ(e.result, "success");
                                                  });

  geometry_msgs_msg_dds__PoseWithCovarianceStamped_ ros_pose{};
  ros_pose.header = MakeHeader("map");
  ros_pose.pose.pose.position = {1, 2, 0};
  ros_pose.pose.pose.orientation = {0, 0, 0.38268343236508978, 0.92387953251128674};
  ros_pose.pose.covariance[35] = 1e-4;
  RoundTrip<geometry_msgs_msg_dds__PoseWithCovarianceStamped_>(
      p, ns_, "ros_pose", QosProfile::kState, ros_pose, [](const auto& e) {
        ExpectHeader(e.header, "map");
        EXPECT_EQ(e.pose.pose.position.y, 2.0);
        EXPECT_EQ(e.pose.pose.orientation.w, 0.92387953251128674);
        EXPECT_EQ(e.pose.covariance[35], 1e-4);
      });

  geometry_msgs_msg_dds__TransformStamped_ transforms[1] = {};
  transforms[0].header = MakeHeader("map");
  transforms[0].child_frame_id = const_cast<char*>("base_link");
  transforms[0].transform.translation = {1, 2, 0};
  transforms[0].transform.rotation = {0, 0, 0, 1};
  tf2_msgs_msg_dds__TFMessage_ tf{};
  tf.transforms = {1, 1, transforms, false};
  RoundTrip<tf2_msgs_msg_dds__TFMessage_>(p, ns_, "tf", QosProfile::kState, tf, [](const auto& e) {
    ASSERT_EQ(e.transforms._length, 1u);
    EXPECT_STREQ(e.transforms._buffer[0].child_frame_id, "base_link");
    EXPECT_EQ(e.transforms._buffer[0].transform.rotation.w, 1.0);
  });

  sensor_msgs_msg_dds__Image_ ros_image{};
  ros_image.header = MakeHeader("camera");
  ros_image.height = 480;
  ros_image.width = 640;
  ros_image.encoding = const_cast<char*>("mono8");
  ros_image.step = 640;
  ros_image.data = {static_cast<uint32_t>(pixels.size()), static_cast<uint32_t>(pixels.size()),
                    pixels.data(), false};
  RoundTrip<sensor_msgs_msg_dds__Image_>(p, ns_, "ros_image", QosProfile::kCommand, ros_image,
                                         [&](const auto& e) {
                                           EXPECT_STREQ(e.encoding, "mono8");
                                           EXPECT_EQ(e.step, 640u);
                                           ASSERT_EQ(e.data._length, pixels.size());
                                           EXPECT_EQ(e.data._buffer[1000], pixels[1000]);
                                         });

  std::vector<uint8_t> jpeg = {0xFF, 0xD8, 0xFF, 0xE0, 1, 2, 3, 0xFF, 0xD9};
  sensor_msgs_msg_dds__CompressedImage_ compressed{};
  compressed.header = MakeHeader("camera");
  compressed.format = const_cast<char*>("bgr8; jpeg compressed bgr8");
  compressed.data = {static_cast<uint32_t>(jpeg.size()), static_cast<uint32_t>(jpeg.size()),
                     jpeg.data(), false};
  RoundTrip<sensor_msgs_msg_dds__CompressedImage_>(
      p, ns_, "compressed_image", QosProfile::kCommand, compressed, [&](const auto& e) {
        EXPECT_STREQ(e.format, "bgr8; jpeg compressed bgr8");
        ASSERT_EQ(e.data._length, jpeg.size());
        EXPECT_EQ(e.data._buffer[3], 0xE0);
      });

  double cd[] = {-0.2, 0.05, 0.001, -0.002, 0.0};
  sensor_msgs_msg_dds__CameraInfo_ info{};
  info.header = MakeHeader("camera");
  info.height = 480;
  info.width = 640;
  info.distortion_model = const_cast<char*>("plumb_bob");
  info.d = {5, 5, cd, false};
  info.k[0] = 400;
  info.p[11] = 0;
  info.roi.do_rectify = true;
  RoundTrip<sensor_msgs_msg_dds__CameraInfo_>(p, ns_, "camera_info", QosProfile::kCommand, info,
                                              [](const auto& e) {
                                                EXPECT_STREQ(e.distortion_model, "plumb_bob");
                                                ASSERT_EQ(e.d._length, 5u);
                                                EXPECT_EQ(e.k[0], 400.0);
                                                EXPECT_TRUE(e.roi.do_rectify);
                                              });

  TearDown();
  peer_ = nullptr;
  EXPECT_EQ(peer_status_, 0) << "the echo peer did not echo all " << kTypes << " types";
}

// The map is transient-local: a reader created after the map was written still gets it,
// and only the latest one (depth 1).
TEST(DdsMap, LateJoinerReceivesTheCurrentMap) {
  const int domain = test::LeaseTestDomain();
  const Participant publisher(domain, "file://" + kConfig);
  const std::string name = RosTopicName("", "zenith/map_" + std::to_string(::getpid()));
  const Topic<zenith_msgs_msg_dds__LandmarkMap_> topic(publisher, name);
  Writer<zenith_msgs_msg_dds__LandmarkMap_> writer(publisher, topic, QosProfile::kMap);
  zenith_msgs_msg_dds__LandmarkMap_ map{};
  map.header = MakeHeader("map");
  for (uint32_t version : {1u, 2u}) {
    map.version = version;
    writer.Write(map);
  }
  const Participant late(domain, "file://" + kConfig);
  const Topic<zenith_msgs_msg_dds__LandmarkMap_> late_topic(late, name);
  Reader<zenith_msgs_msg_dds__LandmarkMap_> reader(late, late_topic, QosProfile::kMap);
  std::vector<uint32_t> versions;
  const auto end = std::chrono::steady_clock::now() + kDeadline;
  while (versions.empty() && std::chrono::steady_clock::now() < end) {
    reader.Wait(std::chrono::milliseconds(100));
    reader.TakeEach(
        [&](const auto& m, const dds_sample_info_t&) { versions.push_back(m.version); });
  }
  ASSERT_EQ(versions.size(), 1u);
  EXPECT_EQ(versions[0], 2u);
}

TEST(DdsNames, RosTopicNamesAndErrors) {
  EXPECT_EQ(RosTopicName("robot1", "pose"), "rt/robot1/pose");
  EXPECT_EQ(RosTopicName("/robot1/", "/pose"), "rt/robot1/pose");
  EXPECT_EQ(RosTopicName("", "tf"), "rt/tf");
  EXPECT_STREQ(zenith_msgs_msg_dds__Pose__desc.m_typename, "zenith_msgs::msg::dds_::Pose_");
  EXPECT_STREQ(geometry_msgs_msg_dds__PoseWithCovarianceStamped__desc.m_typename,
               "geometry_msgs::msg::dds_::PoseWithCovarianceStamped_");
  EXPECT_THROW(Check(DDS_RETCODE_BAD_PARAMETER, "test"), BadParameterError);
  EXPECT_THROW(Check(DDS_RETCODE_TIMEOUT, "test"), TimeoutError);
  EXPECT_EQ(Check(3, "test"), 3);
  EXPECT_THROW(
      Participant(test::LeaseTestDomain(),
                  "<CycloneDDS><Domain><General><Interfaces><NetworkInterface "
                  "address=\"not-an-address\"/></Interfaces></General></Domain></CycloneDDS>"),
      Error);
}

}  // namespace
}  // namespace zenith::dds
