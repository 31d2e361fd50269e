// Lifecycle over DDS with real Cyclone participants: commands and states correlated by
// request id, a refused activation naming the bad parameter, garbage commands answered
// while the component keeps running.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <map>

#include "zenith/runtime/lifecycle_endpoint.hpp"

namespace zenith::runtime {
namespace {

const std::string kConfig = "file://" ZENITH_SOURCE_DIR "/config/cyclonedds-loopback.xml";

class Camera : public Component {
 public:
  explicit Camera(std::string name) : Component(std::move(name)) {
    parameters().Declare({"rate_hz", 30.0, "frames per second", 1.0, 200.0});
    parameters().Declare(
        {"device", std::string(""), "camera id; empty is not allowed to activate"});
  }

 protected:
  bool ValidateParameters(std::string* why) const override {
    if (parameters().Get<std::string>("device").empty()) {
      *why = "parameter 'device': needs a camera id";
      return false;
    }
    return true;
  }
};

struct Reply {
  std::string state, result, message;
};

class LifecycleOverDds : public ::testing::Test {
 protected:
  // Cyclone maps domain d to ports 7400 + 250 d: stay below 230.
  const dds_domainid_t domain_ = 150 + static_cast<dds_domainid_t>(::getpid() % 70);
  const std::string ns_ = "robot" + std::to_string(::getpid());
  dds::Participant component_side_{domain_, kConfig};
  dds::Participant controller_{domain_, kConfig};
  Camera camera_{"camera"};
  LifecycleEndpoint endpoint_{component_side_, ns_, camera_};
  dds::Topic<zenith_msgs_msg_dds__LifecycleCommand_> command_topic_{
      controller_, LifecycleEndpoint::CommandTopic(ns_)};
  dds::Topic<zenith_msgs_msg_dds__ComponentState_> state_topic_{controller_,
                                                                LifecycleEndpoint::StateTopic(ns_)};
  dds::Writer<zenith_msgs_msg_dds__LifecycleCommand_> commands_{controller_, command_topic_,
                                                                dds::QosProfile::kCommand};
  dds::Reader<zenith_msgs_msg_dds__ComponentState_> states_{controller_, state_topic_,
                                                            dds::QosProfile::kCommand};
  std::uint64_t next_id_ = 1;

  // Sends a command and serves the endpoint until the reply with its request id arrives.
  Reply Send(const char* component, const char* transition) {
    const std::uint64_t id = next_id_++;
    zenith_msgs_msg_dds__LifecycleCommand_ c{};
    c.header.frame_id = const_cast<char*>("");
    c.request_id = id;
    c.component_name = const_cast<char*>(component);
    c.transition = const_cast<char*>(transition);
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (commands_.Matched() == 0 && std::chrono::steady_clock::now() < end)
      dds_sleepfor(DDS_MSECS(5));
    commands_.Write(c);
    std::map<std::uint64_t, Reply> replies;
    while (!replies.count(id) && std::chrono::steady_clock::now() < end) {
      endpoint_.Poll();
      states_.Wait(std::chrono::milliseconds(20));
      states_.TakeEach(
          [&](const zenith_msgs_msg_dds__ComponentState_& s, const dds_sample_info_t&) {
            replies[s.request_id] = {s.state, s.result, s.message};
          });
    }
    return replies.count(id) ? replies[id] : Reply{"", "no reply", ""};
  }
};

TEST_F(LifecycleOverDds, TransitionsRefusalsAndGarbage) {
  Reply r = Send("camera", "configure");
  EXPECT_EQ(r.result, "success");
  EXPECT_EQ(r.state, "inactive");
  r = Send("camera", "activate");  // device is empty: refused
  EXPECT_EQ(r.result, "failure");
  EXPECT_EQ(r.state, "inactive");
  EXPECT_NE(r.message.find("parameter 'device'"), std::string::npos) << r.message;
  r = Send("camera", "explode");
  EXPECT_EQ(r.result, "failure");
  EXPECT_NE(r.message.find("unknown transition 'explode'"), std::string::npos) << r.message;
  r = Send("camera", "");
  EXPECT_EQ(r.result, "failure");
  camera_.parameters().Set("device", std::string("sim"));
  r = Send("camera", "activate");
  EXPECT_EQ(r.result, "success");
  EXPECT_EQ(r.state, "active");
  EXPECT_EQ(camera_.state(), State::kActive);  // still running after the garbage
  // A command for another component gets no reply from this one.
  zenith_msgs_msg_dds__LifecycleCommand_ other{};
  other.header.frame_id = const_cast<char*>("");
  other.request_id = 999;
  other.component_name = const_cast<char*>("mapper");
  other.transition = const_cast<char*>("shutdown");
  commands_.Write(other);
  for (int i = 0; i < 20; ++i) {
    endpoint_.Poll();
    dds_sleepfor(DDS_MSECS(5));
  }
  EXPECT_EQ(camera_.state(), State::kActive);
  r = Send("camera", "shutdown");
  EXPECT_EQ(r.state, "finalized");
}

}  // namespace
}  // namespace zenith::runtime
