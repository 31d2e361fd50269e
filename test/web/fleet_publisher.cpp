// A fleet for the web monitor's load test, without cameras: ROBOTS robots (rt/robot<i>/...)
// drive circles and publish poses and their ground truth at RATE Hz, a debug overlay
// (640 x 480, JPEG as the localizer sends it to monitors) once a second, and one DiagnosticArray a
// second for their components, next to a map of LANDMARKS landmarks; for SECONDS, then it exits.
//   usage: web_fleet_publisher ROBOTS RATE_HZ LANDMARKS SECONDS
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <string>
#include <thread>
#include <vector>

#include "zenith/landmark/codec.hpp"
#include "zenith/messages/messages.hpp"
#include "zenith/messages/topics.hpp"
#include "zenith/runtime/diagnostics.hpp"

namespace {

std::atomic<bool> g_stop{false};
extern "C" void OnStop(int) { g_stop = true; }

using namespace zenith;

struct Robot {
  std::string ns;
  std::unique_ptr<dds::Publisher<zenith_msgs_msg_dds__Pose_>> poses, truths;
  std::unique_ptr<dds::Publisher<sensor_msgs_msg_dds__CompressedImage_>> overlays;
  double centre_x_m, centre_y_m, radius_m, phase_rad;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s ROBOTS RATE_HZ LANDMARKS SECONDS\n", argv[0]);
    return 2;
  }
  const int robots_n = std::atoi(argv[1]), landmarks_n = std::atoi(argv[3]);
  const double rate_hz = std::atof(argv[2]), seconds = std::atof(argv[4]);
  if (robots_n < 1 || robots_n > 200 || !(rate_hz > 0 && rate_hz <= 200) || landmarks_n < 1 ||
      !(seconds > 0)) {
    std::fprintf(stderr, "%s: expected 1-200 robots, a rate in (0, 200] Hz, landmarks, seconds\n",
                 argv[0]);
    return 2;
  }
  std::signal(SIGINT, OnStop);
  std::signal(SIGTERM, OnStop);
  const char* domain = std::getenv("ZENITH_DOMAIN_ID");
  dds::Participant participant(domain ? std::atoi(domain) : 0);

  // A grid of landmarks every 2.5 m, the robots' circles among them.
  const int side = static_cast<int>(std::ceil(std::sqrt(landmarks_n)));
  LandmarkMap map;
  for (int i = 0, id = 1; i < landmarks_n; ++i, ++id) {
    while (!IsValidId(id)) ++id;
    MapLandmark l;
    l.id = id;
    l.x_m = 2.5 * (i % side);
    l.y_m = 2.5 * (i / side);
    l.z_m = 2.8;
    l.std_xy_m = 0.001 + 0.0001 * (i % 7);
    l.observations = 10 + i % 50;
    map.landmarks.push_back(l);
  }
  dds::Publisher<zenith_msgs_msg_dds__LandmarkMap_> maps(
      participant, dds::RosTopicName("", messages::topics::kMap), dds::QosProfile::kMap);
  std::string why;
  if (!map.IsValid(&why)) {
    std::fprintf(stderr, "%s: the map it made is not valid: %s\n", argv[0], why.c_str());
    return 1;
  }
  const messages::MapMessage map_message(map, "load", 1, messages::NowNs());
  maps.Write(map_message.get());

  std::vector<Robot> robots;
  const double extent_m = 2.5 * (side - 1);
  for (int i = 0; i < robots_n; ++i) {
    Robot r;
    r.ns = "robot" + std::to_string(i + 1);
    r.poses = std::make_unique<dds::Publisher<zenith_msgs_msg_dds__Pose_>>(
        participant, dds::RosTopicName(r.ns, messages::topics::kPose), dds::QosProfile::kState);
    r.truths = std::make_unique<dds::Publisher<zenith_msgs_msg_dds__Pose_>>(
        participant, dds::RosTopicName(r.ns, messages::topics::kGroundTruth),
        dds::QosProfile::kState);
    r.overlays = std::make_unique<dds::Publisher<sensor_msgs_msg_dds__CompressedImage_>>(
        participant, dds::RosTopicName(r.ns, messages::topics::kDebugImageCompressed),
        dds::QosProfile::kImage);
    r.centre_x_m = extent_m * (0.2 + 0.6 * ((i * 37) % 100) / 100.0);
    r.centre_y_m = extent_m * (0.2 + 0.6 * ((i * 61) % 100) / 100.0);
    r.radius_m = 1.0 + 0.2 * (i % 5);
    r.phase_rad = i;
    robots.push_back(std::move(r));
  }
  runtime::DiagnosticsWriter diagnostics(participant);
  cv::Mat overlay(480, 640, CV_8UC3);

  const auto period = std::chrono::duration<double>(1.0 / rate_hz);
  const auto start = std::chrono::steady_clock::now();
  auto next = start;
  long long tick = 0;
  const long long ticks_per_second = std::max(1LL, std::llround(rate_hz));
  while (!g_stop &&
         std::chrono::steady_clock::now() - start < std::chrono::duration<double>(seconds)) {
    const std::int64_t now_ns = messages::NowNs();
    const double t_s = tick / rate_hz;
    for (Robot& r : robots) {
      const double angle = r.phase_rad + 0.5 * t_s / r.radius_m;  // 0.5 m/s
      localize::RobotPose truth;
      truth.time_ns = now_ns;
      truth.x_m = r.centre_x_m + r.radius_m * std::cos(angle);
      truth.y_m = r.centre_y_m + r.radius_m * std::sin(angle);
      truth.yaw_rad = std::remainder(angle + M_PI / 2, 2 * M_PI);
      localize::RobotPose pose = truth;
      pose.x_m += 0.0003 * std::sin(7 * t_s);  // a localizer's sub-millimetre error
      pose.covariance = Eigen::Vector3d(1e-7, 2e-7, 1e-6).asDiagonal();
      pose.landmarks_used = {2, 4};
      const messages::PoseMessage pose_message(pose, {}, 1), truth_message(truth, {}, 1);
      r.truths->Write(truth_message.get());
      r.poses->Write(pose_message.get());
      if (tick % ticks_per_second == 0) {
        overlay.setTo(cv::Scalar(20, 20, 20));
        cv::putText(overlay, r.ns + " t=" + std::to_string(tick / ticks_per_second), {20, 240},
                    cv::FONT_HERSHEY_SIMPLEX, 2.0, cv::Scalar(80, 220, 80), 3);
        const messages::RosCompressedImageMessage image(overlay, 85, now_ns, "camera");
        r.overlays->Write(image.get());
      }
    }
    if (tick % ticks_per_second == 0) {
      std::vector<runtime::ComponentReport> reports;
      for (const Robot& r : robots) {
        for (const char* component : {"camera", "localizer"}) {
          runtime::StatusReport s(std::string(component) + " of a load test");
          s.Set("state", "active").Set("frames", tick).Set("latency_p99_ms", 12.5);
          reports.push_back({"/" + r.ns + "/" + component, r.ns + "_container", s});
        }
      }
      diagnostics.Write(reports);
    }
    ++tick;
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    std::this_thread::sleep_until(next);
  }
  std::printf("published %lld ticks of %d robots\n", tick, robots_n);
  return 0;
}
