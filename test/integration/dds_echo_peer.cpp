// A second process for the DDS tests: echoes every sample of rt/<ns>/ping_<type> to
// rt/<ns>/pong_<type>, for each of our types, until it has echoed `count` samples or
// nothing has come for a minute. Usage: dds_echo_peer DOMAIN CONFIG NAMESPACE COUNT
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "zenith/dds/types.hpp"

namespace {

using namespace zenith::dds;

struct EchoBase {
  virtual ~EchoBase() = default;
  virtual int Pump() = 0;
};

template <typename T>
struct Echo : EchoBase {
  Echo(const Participant& p, const std::string& ns, const std::string& name, QosProfile qos)
      : in(p, RosTopicName(ns, "ping_" + name)),
        out(p, RosTopicName(ns, "pong_" + name)),
        reader(p, in, qos),
        writer(p, out, qos) {}
  int Pump() override {
    // Echo only once the echo writer has matched the test's reader: a volatile sample
    // written before that is lost. Until then the ping waits in the reader's cache.
    if (writer.Matched() == 0) return 0;
    return reader.TakeEach(
        [&](const T& sample, const dds_sample_info_t&) { writer.Write(sample); });
  }
  Topic<T> in, out;
  Reader<T> reader;
  Writer<T> writer;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: dds_echo_peer DOMAIN CONFIG NAMESPACE COUNT\n");
    return 2;
  }
  const int domain = std::atoi(argv[1]), count = std::atoi(argv[4]);
  const std::string ns = argv[3];
  try {
    const Participant participant(domain, std::string("file://") + argv[2]);
    std::vector<std::unique_ptr<EchoBase>> echoes;
    echoes.emplace_back(
        new Echo<zenith_msgs_msg_dds__Pose_>(participant, ns, "pose", QosProfile::kState));
    echoes.emplace_back(
        new Echo<zenith_msgs_msg_dds__LandmarkMap_>(participant, ns, "map", QosProfile::kCommand));
    echoes.emplace_back(new Echo<zenith_msgs_msg_dds__LandmarkObservations_>(
        participant, ns, "observations", QosProfile::kState));
    echoes.emplace_back(
        new Echo<zenith_msgs_msg_dds__Image_>(participant, ns, "image", QosProfile::kCommand));
    echoes.emplace_back(new Echo<zenith_msgs_msg_dds__CalibrationRequest_>(
        participant, ns, "calibration_request", QosProfile::kCommand));
    echoes.emplace_back(new Echo<zenith_msgs_msg_dds__CalibrationResult_>(
        participant, ns, "calibration_result", QosProfile::kCommand));
    echoes.emplace_back(new Echo<zenith_msgs_msg_dds__LifecycleCommand_>(
        participant, ns, "lifecycle", QosProfile::kCommand));
    echoes.emplace_back(new Echo<zenith_msgs_msg_dds__ComponentState_>(participant, ns, "state",
                                                                       QosProfile::kCommand));
    echoes.emplace_back(new Echo<geometry_msgs_msg_dds__PoseWithCovarianceStamped_>(
        participant, ns, "ros_pose", QosProfile::kState));
    echoes.emplace_back(
        new Echo<tf2_msgs_msg_dds__TFMessage_>(participant, ns, "tf", QosProfile::kState));
    echoes.emplace_back(
        new Echo<sensor_msgs_msg_dds__Image_>(participant, ns, "ros_image", QosProfile::kCommand));
    echoes.emplace_back(new Echo<sensor_msgs_msg_dds__CompressedImage_>(
        participant, ns, "compressed_image", QosProfile::kCommand));
    echoes.emplace_back(new Echo<sensor_msgs_msg_dds__CameraInfo_>(participant, ns, "camera_info",
                                                                   QosProfile::kCommand));
    std::printf("ready\n");
    std::fflush(stdout);
    int echoed = 0;
    constexpr auto kIdleLimit = std::chrono::seconds(60);  // the test's steps are 30 s each
    auto last_echo = std::chrono::steady_clock::now();
    while (echoed < count && std::chrono::steady_clock::now() - last_echo < kIdleLimit) {
      int pumped = 0;
      for (auto& e : echoes) pumped += e->Pump();
      echoed += pumped;
      if (pumped > 0) last_echo = std::chrono::steady_clock::now();
      if (pumped == 0) dds_sleepfor(DDS_MSECS(1));  // polling the readers, not synchronising
    }
    return echoed >= count ? 0 : 1;
  } catch (const Error& e) {
    std::fprintf(stderr, "dds_echo_peer: %s\n", e.what());
    return 1;
  }
}
