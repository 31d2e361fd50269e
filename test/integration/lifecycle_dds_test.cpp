// Lifecycle over DDS with real Cyclone participants: commands and states correlated by
// request id, a refused activation naming the bad parameter, garbage commands answered
// while the component keeps running.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "support/test_domain.hpp"
#include "zenith/io/error.hpp"
#include "zenith/runtime/container.hpp"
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
  const dds_domainid_t domain_ = test::LeaseTestDomain();
  const std::string ns_ = "robot" + std::to_string(::getpid());
  dds::Participant component_side_{domain_, kConfig};
  dds::Participant controller_{domain_, kConfig};
  Camera camera_{"camera"};
  Camera camera2_{"camera2"};
  std::vector<std::string> log_;
  const std::function<void(const std::string&)> to_log_ = [this](const std::string& line) {
    log_.push_back(line);
  };
  LifecycleEndpoint endpoint_{component_side_, ns_, camera_, false, to_log_};
  // A second component in a container whose launch file allows remote shutdown.
  LifecycleEndpoint endpoint2_{component_side_, ns_, camera2_, true, to_log_};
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
      endpoint2_.Poll();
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
  // shutdown and cleanup from outside: refused, naming the launch file's key.
  log_.clear();
  r = Send("camera", "shutdown");
  EXPECT_EQ(r.result, "failure");
  EXPECT_EQ(r.state, "active");
  EXPECT_NE(r.message.find("allow_remote_shutdown: true"), std::string::npos) << r.message;
  ASSERT_EQ(log_.size(), 1u);
  // Logged with the sender's identity: the controller's participant.
  const dds_guid_t controller = dds::GuidOf(controller_.get());
  char prefix[12];
  std::snprintf(prefix, sizeof prefix, "%02x%02x%02x%02x", controller.v[0], controller.v[1],
                controller.v[2], controller.v[3]);
  EXPECT_NE(log_[0].find("lifecycle: camera shutdown (request"), std::string::npos) << log_[0];
  EXPECT_NE(log_[0].find(std::string("of participant ") + prefix), std::string::npos) << log_[0];
  EXPECT_NE(log_[0].find("failure"), std::string::npos) << log_[0];
  r = Send("camera", "deactivate");
  EXPECT_EQ(r.state, "inactive");
  r = Send("camera", "cleanup");
  EXPECT_EQ(r.result, "failure");
  EXPECT_EQ(r.state, "inactive");
  EXPECT_EQ(camera_.state(), State::kInactive);
  // Where the launch file allows it, shutdown from outside finalizes.
  r = Send("camera2", "shutdown");
  EXPECT_EQ(r.result, "success");
  EXPECT_EQ(r.state, "finalized");
  EXPECT_EQ(camera2_.state(), State::kFinalized);
}

}  // namespace
}  // namespace zenith::runtime

namespace zenith::runtime {
namespace {

// A container of one component whose worker dies (std::bad_alloc, as a read without a
// bound ends) 100 ms after activation: it must not stay "active".
std::string FaultyLaunch(dds_domainid_t domain, const std::string& ns,
                         const std::string& on_fault) {
  return "container: {name: faulty, domain_id: " + std::to_string(domain) +
         ", dds_config: " ZENITH_SOURCE_DIR "/config/cyclonedds-loopback.xml, namespace: " + ns +
         ", on_fault: " + on_fault +
         "}\nlibraries: [" ZENITH_TEST_COMPONENTS
         "]\ncomponents:\n  - {type: zenith::test::DyingWorker, name: worker}\n";
}

TEST(ContainerFaults, ADeadWorkerIsDeactivatedAndReportedAsAnError) {
  const dds_domainid_t domain = test::LeaseTestDomain();
  const std::string ns = "faulty" + std::to_string(::getpid());
  dds::Participant watcher{domain, kConfig};
  dds::Subscriber<zenith_msgs_msg_dds__ComponentState_> states{
      watcher, LifecycleEndpoint::StateTopic(ns), dds::QosProfile::kCommand};
  dds::Subscriber<diagnostic_msgs_msg_dds__DiagnosticArray_> diagnostics{
      watcher, DiagnosticsTopic(), dds::QosProfile::kState};
  Container container(ParseLaunchFile(FaultyLaunch(domain, ns, "deactivate"), "faulty.yaml", ""),
                      {});
  container.Load();
  ASSERT_TRUE(container.Start().empty());
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (states.Matched() == 0 && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::atomic<bool> stop{false};
  std::thread spin([&] { container.Spin(stop, std::chrono::milliseconds(100)); });
  std::string error_message, error_state;
  while (error_message.empty() && std::chrono::steady_clock::now() < end) {
    states.Wait(std::chrono::milliseconds(50));
    states.TakeEach([&](const zenith_msgs_msg_dds__ComponentState_& s, const dds_sample_info_t&) {
      if (std::string(s.result) == "error") {
        error_message = s.message;
        error_state = s.state;
      }
    });
  }
  // The same on rt/diagnostics, as ROS 2's diagnostic tools read it: the worker's
  // DiagnosticStatus at ERROR, with its state and fault among the values.
  std::optional<ComponentReport> diagnosed;
  while (!diagnosed && std::chrono::steady_clock::now() < end) {
    diagnostics.Wait(std::chrono::milliseconds(50));
    diagnostics.TakeEach(
        [&](const diagnostic_msgs_msg_dds__DiagnosticArray_& m, const dds_sample_info_t&) {
          for (ComponentReport& r : ParseDiagnostics(m))
            if (r.name == "/" + ns + "/worker" && r.report.Get("fault") &&
                r.report.Get("state") == "inactive")
              diagnosed = std::move(r);
        });
  }
  stop = true;
  spin.join();
  ASSERT_TRUE(diagnosed.has_value());
  EXPECT_EQ(diagnosed->report.level(), StatusReport::Level::kError) << diagnosed->report.ToText();
  EXPECT_EQ(diagnosed->report.Get("fault"), "std::bad_alloc");
  EXPECT_EQ(diagnosed->report.Get("state"), "inactive");
  EXPECT_EQ(diagnosed->hardware_id, "faulty");
  EXPECT_EQ(error_state, "inactive");
  EXPECT_NE(error_message.find("worker stopped: std::bad_alloc; deactivated"), std::string::npos)
      << error_message;
  EXPECT_FALSE(container.faulted());
  std::string report;
  EXPECT_FALSE(container.Healthy(&report));  // launched active, now inactive
  EXPECT_NE(report.find("worker inactive (launched active): ERROR: "), std::string::npos) << report;
  EXPECT_NE(report.find("fault=std::bad_alloc"), std::string::npos) << report;
  // An operator may try again: the fault clears with a new activation.
  std::string why;
  EXPECT_EQ(container.Apply("worker", Transition::kActivate, &why), Result::kSuccess);
  EXPECT_TRUE(container.components()[0]->Fault().empty());
  container.Stop();
}

TEST(ContainerFaults, OnFaultExitStopsTheContainer) {
  const dds_domainid_t domain = test::LeaseTestDomain();
  Container container(
      ParseLaunchFile(FaultyLaunch(domain, "faulty_exit", "exit"), "faulty.yaml", ""), {});
  container.Load();
  ASSERT_TRUE(container.Start().empty());
  std::atomic<bool> stop{false};
  std::atomic<bool> returned{false};
  std::thread spin([&] {
    container.Spin(stop, std::chrono::milliseconds(100));
    returned = true;
  });
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!returned && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const bool by_itself = returned;
  stop = true;
  spin.join();
  EXPECT_TRUE(by_itself);
  EXPECT_TRUE(container.faulted());
  try {
    ParseLaunchFile(FaultyLaunch(domain, "x", "restart"), "faulty.yaml", "");
    ADD_FAILURE() << "on_fault: restart accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("on_fault: expected deactivate or exit, got 'restart'"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace zenith::runtime

namespace zenith::runtime {
namespace {

// Two components whose deactivation takes 3 s and no time: while the first is stuck in
// it, the container still answers for it (busy), reports it, and serves the other.
TEST(ContainerThreads, ABlockedTransitionHoldsUpOnlyItsComponent) {
  const dds_domainid_t domain = test::LeaseTestDomain();
  const std::string ns = "blocked" + std::to_string(::getpid());
  const std::string launch =
      "container: {name: blocked, domain_id: " + std::to_string(domain) +
      ", dds_config: " ZENITH_SOURCE_DIR "/config/cyclonedds-loopback.xml, namespace: " + ns +
      "}\nlibraries: [" ZENITH_TEST_COMPONENTS
      "]\ncomponents:\n"
      "  - {type: zenith::test::StuckOnDeactivate, name: slow, parameters: {block_s: 3}}\n"
      "  - {type: zenith::test::StuckOnDeactivate, name: quick, parameters: {block_s: 0}}\n";
  Container container(ParseLaunchFile(launch, "blocked.yaml", ""), {});
  container.Load();
  ASSERT_TRUE(container.Start().empty());
  dds::Participant operator_side{domain, kConfig};
  dds::Topic<zenith_msgs_msg_dds__LifecycleCommand_> command_topic{
      operator_side, LifecycleEndpoint::CommandTopic(ns)};
  dds::Writer<zenith_msgs_msg_dds__LifecycleCommand_> commands{operator_side, command_topic,
                                                               dds::QosProfile::kCommand};
  dds::Subscriber<zenith_msgs_msg_dds__ComponentState_> states{
      operator_side, LifecycleEndpoint::StateTopic(ns), dds::QosProfile::kCommand};
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while ((commands.Matched() == 0 || states.Matched() == 0) &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::atomic<bool> stop{false};
  std::thread spin([&] { container.Spin(stop, std::chrono::milliseconds(100)); });

  struct Seen {
    std::string component, state, result, message;
    std::uint64_t request_id;
    std::chrono::steady_clock::time_point at;
  };
  std::vector<Seen> seen;
  const auto send = [&](std::uint64_t id, const char* component, const char* transition) {
    zenith_msgs_msg_dds__LifecycleCommand_ c{};
    c.header.frame_id = const_cast<char*>("");
    c.request_id = id;
    c.component_name = const_cast<char*>(component);
    c.transition = const_cast<char*>(transition);
    commands.Write(c);
    return std::chrono::steady_clock::now();
  };
  // Reads states until `until` holds for one or the time is up.
  const auto read_until = [&](double seconds, const std::function<bool(const Seen&)>& until) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      states.Wait(std::chrono::milliseconds(20));
      bool found = false;
      states.TakeEach([&](const zenith_msgs_msg_dds__ComponentState_& s, const dds_sample_info_t&) {
        seen.push_back({s.component_name, s.state, s.result, s.message, s.request_id,
                        std::chrono::steady_clock::now()});
        found = found || until(seen.back());
      });
      if (found) return true;
    }
    return false;
  };
  const auto seconds_since = [](std::chrono::steady_clock::time_point t0,
                                std::chrono::steady_clock::time_point t1) {
    return std::chrono::duration<double>(t1 - t0).count();
  };

  const auto slow_sent = send(1, "slow", "deactivate");
  // The slow one is reported busy in its periodic state while its deactivation runs.
  EXPECT_TRUE(read_until(2.5, [](const Seen& s) {
    return s.component == "slow" && s.request_id == 0 &&
           s.message.find("busy: deactivate for") != std::string::npos;
  })) << "no busy state for the blocked component";
  // The answer to request `id`, read within `seconds` (an empty result when none came).
  const auto answer_to = [&](std::uint64_t id, double seconds) {
    Seen answer{};
    read_until(seconds, [&](const Seen& s) {
      if (s.request_id == id) answer = s;
      return s.request_id == id;
    });
    return answer;
  };
  // A second command for it is answered at once: busy.
  const auto again_sent = send(2, "slow", "deactivate");
  const Seen busy_answer = answer_to(2, 2.0);
  EXPECT_EQ(busy_answer.result, "failure");
  EXPECT_NE(busy_answer.message.find("busy: deactivate under way for"), std::string::npos)
      << busy_answer.message;
  EXPECT_LT(seconds_since(again_sent, busy_answer.at), 1.0);
  // The other component is served meanwhile.
  const auto quick_sent = send(3, "quick", "deactivate");
  const Seen quick_answer = answer_to(3, 2.0);
  EXPECT_EQ(quick_answer.result, "success");
  EXPECT_EQ(quick_answer.state, "inactive");
  EXPECT_LT(seconds_since(quick_sent, quick_answer.at), 1.0);
  std::string report;
  container.Healthy(&report);
  EXPECT_NE(report.find("slow active (launched active): WARN: "), std::string::npos) << report;
  EXPECT_NE(report.find("busy: deactivate for"), std::string::npos) << report;
  // Structured: the slow one WARN with how long its transition has run; the quick one WARN
  // too, deactivated below the state it was launched to.
  for (const ComponentReport& r : container.Reports()) {
    EXPECT_EQ(r.report.level(), StatusReport::Level::kWarn) << r.name << ": " << r.report.ToText();
    if (r.name.size() >= 5 && r.name.compare(r.name.size() - 5, 5, "/slow") == 0) {
      EXPECT_GT(r.report.Number("transition_running_s").value_or(-1), 0.0) << r.report.ToText();
    } else {
      EXPECT_NE(r.report.summary().find("launched active, now inactive"), std::string::npos)
          << r.report.ToText();
      EXPECT_FALSE(r.report.Get("transition_running_s").has_value());
    }
  }
  // And the slow one answers its own command when it returns, after its 3 s.
  const Seen slow_answer = answer_to(1, 10.0);
  EXPECT_EQ(slow_answer.result, "success");
  EXPECT_EQ(slow_answer.state, "inactive");
  EXPECT_GE(seconds_since(slow_sent, slow_answer.at), 2.9);
  stop = true;
  spin.join();
  container.Stop();
}

}  // namespace
}  // namespace zenith::runtime
