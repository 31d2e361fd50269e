// zenith topics | echo | lifecycle: looking at and steering a running system over DDS.
#include <chrono>
#include <functional>
#include <iostream>
#include <map>
#include <set>
#include <thread>

#include "commands.hpp"
#include "dds_cli.hpp"
#include "zenith/dds/topic_watcher.hpp"
#include "zenith/io/error.hpp"
#include "zenith/runtime/component.hpp"
#include "zenith/runtime/lifecycle_client.hpp"

namespace zenith::cli {

namespace {

using Clock = std::chrono::steady_clock;

// Topics seen on the domain within `wait` (zenith/dds/topic_watcher.hpp).
std::map<std::string, dds::TopicEndpoints> DiscoverTopics(const dds::Participant& participant,
                                                          std::chrono::milliseconds wait) {
  dds::TopicWatcher watcher(participant);
  const auto end = Clock::now() + wait;
  do {
    watcher.Poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  } while (Clock::now() < end);
  watcher.Poll();
  return watcher.topics();
}

std::chrono::milliseconds WaitFromArgs(const ParsedArgs& args, double fallback_s) {
  const double s = args.GetDouble("wait-s", fallback_s);
  return std::chrono::milliseconds(static_cast<long long>(s * 1000));
}

int RunTopics(const ParsedArgs& args) {
  const auto participant = ParticipantFromArgs(args);
  const auto topics = DiscoverTopics(*participant, WaitFromArgs(args, 2.0));
  for (const auto& [name, t] : topics) {
    std::string types;
    for (const auto& type : t.types) types += (types.empty() ? "" : ",") + type;
    std::cout << name << "  " << types << "  writers " << t.writers << "  readers " << t.readers
              << "\n";
  }
  if (topics.empty()) std::cerr << "no topics seen (is anything running on this domain?)\n";
  return 0;
}

// Echo of one known type: prints `count` samples (0: until --timeout-s) as JSON lines.
template <typename T>
int Echo(const dds::Participant& participant, const std::string& topic, dds::QosProfile qos,
         long long count, Clock::time_point deadline) {
  dds::Subscriber<T> subscriber(participant, topic, qos);
  long long printed = 0;
  while ((count == 0 || printed < count) && Clock::now() < deadline) {
    if (!subscriber.Wait(std::chrono::milliseconds(100))) continue;
    subscriber.TakeEach([&](const T& sample, const dds_sample_info_t&) {
      if (count != 0 && printed >= count) return;
      std::cout << ToJson(sample) << "\n" << std::flush;
      ++printed;
    });
  }
  return count != 0 && printed < count ? 1 : 0;
}

using EchoFunction =
    std::function<int(const dds::Participant&, const std::string&, long long, Clock::time_point)>;

template <typename T>
EchoFunction EchoOf(dds::QosProfile qos) {
  return [qos](const dds::Participant& p, const std::string& topic, long long count,
               Clock::time_point deadline) { return Echo<T>(p, topic, qos, count, deadline); };
}

const std::map<std::string, EchoFunction>& EchoTypes() {
  using dds::QosProfile;
  static const std::map<std::string, EchoFunction> types = {
      {"zenith_msgs::msg::dds_::Pose_", EchoOf<zenith_msgs_msg_dds__Pose_>(QosProfile::kState)},
      {"zenith_msgs::msg::dds_::LandmarkMap_",
       EchoOf<zenith_msgs_msg_dds__LandmarkMap_>(QosProfile::kMap)},
      {"zenith_msgs::msg::dds_::LandmarkObservations_",
       EchoOf<zenith_msgs_msg_dds__LandmarkObservations_>(QosProfile::kState)},
      {"zenith_msgs::msg::dds_::Image_", EchoOf<zenith_msgs_msg_dds__Image_>(QosProfile::kImage)},
      {"zenith_msgs::msg::dds_::CalibrationRequest_",
       EchoOf<zenith_msgs_msg_dds__CalibrationRequest_>(QosProfile::kCommand)},
      {"zenith_msgs::msg::dds_::CalibrationResult_",
       EchoOf<zenith_msgs_msg_dds__CalibrationResult_>(QosProfile::kCommand)},
      {"zenith_msgs::msg::dds_::LifecycleCommand_",
       EchoOf<zenith_msgs_msg_dds__LifecycleCommand_>(QosProfile::kCommand)},
      {"zenith_msgs::msg::dds_::ComponentState_",
       EchoOf<zenith_msgs_msg_dds__ComponentState_>(QosProfile::kCommand)},
      {"diagnostic_msgs::msg::dds_::DiagnosticArray_",
       EchoOf<diagnostic_msgs_msg_dds__DiagnosticArray_>(QosProfile::kState)},
      {"geometry_msgs::msg::dds_::PoseWithCovarianceStamped_",
       EchoOf<geometry_msgs_msg_dds__PoseWithCovarianceStamped_>(QosProfile::kState)},
      {"tf2_msgs::msg::dds_::TFMessage_", EchoOf<tf2_msgs_msg_dds__TFMessage_>(QosProfile::kState)},
      {"sensor_msgs::msg::dds_::Image_", EchoOf<sensor_msgs_msg_dds__Image_>(QosProfile::kImage)},
      {"sensor_msgs::msg::dds_::CompressedImage_",
       EchoOf<sensor_msgs_msg_dds__CompressedImage_>(QosProfile::kImage)},
      {"sensor_msgs::msg::dds_::CameraInfo_",
       EchoOf<sensor_msgs_msg_dds__CameraInfo_>(QosProfile::kState)},
  };
  return types;
}

int RunEcho(const ParsedArgs& args) {
  const std::string topic = DdsTopicName(args.positionals().at(0));
  const long long count = args.GetInt("count", 0);
  const double timeout_s = args.GetDouble("timeout-s", count > 0 ? 10.0 : 1e9);
  const auto deadline = Clock::now() + std::chrono::milliseconds(
                                           static_cast<long long>(std::min(timeout_s, 1e9) * 1000));
  const auto participant = ParticipantFromArgs(args);
  std::string type = args.GetOr("type", "");
  if (type.empty()) {
    // The type from discovery: wait until some writer or reader of the topic shows up.
    const auto wait_end = Clock::now() + WaitFromArgs(args, 5.0);
    while (type.empty() && Clock::now() < wait_end) {
      const auto topics = DiscoverTopics(*participant, std::chrono::milliseconds(200));
      const auto it = topics.find(topic);
      if (it != topics.end() && !it->second.types.empty()) type = *it->second.types.begin();
    }
    if (type.empty())
      throw InputError("topic " + topic + ": nothing publishes or subscribes it (give --type " +
                       "to wait for it anyway)");
  }
  const auto it = EchoTypes().find(type);
  if (it == EchoTypes().end()) {
    std::string known;
    for (const auto& [name, f] : EchoTypes()) known += "\n  " + name;
    throw InputError("topic " + topic + ": type " + type +
                     " is not one zenith can print; known:" + known);
  }
  return it->second(*participant, topic, count, deadline);
}

int RunLifecycle(const ParsedArgs& args) {
  if (args.positionals().size() != 2)
    throw UsageError(
        "expected NAME and a transition or state, e.g. `zenith lifecycle camera activate`");
  const std::string component = args.positionals()[0];
  const std::string target = args.positionals()[1];
  // A state names the transitions that lead to it, tried in order.
  const std::map<std::string, std::vector<std::string>> to_state = {
      {"active", {"configure", "activate"}},
      {"inactive", {"deactivate", "configure"}},
      {"unconfigured", {"cleanup"}},
      {"finalized", {"shutdown"}}};
  std::vector<std::string> steps;
  const bool is_state = to_state.count(target) > 0;
  if (is_state) {
    steps = to_state.at(target);
  } else if (runtime::ParseTransition(target)) {
    steps = {target};
  } else {
    throw UsageError("'" + target +
                     "': expected a transition (configure, activate, deactivate, cleanup, "
                     "shutdown) or a state (unconfigured, inactive, active, finalized)");
  }
  const auto participant = ParticipantFromArgs(args);
  const std::string ns = args.GetOr("namespace", "");
  runtime::LifecycleClient client(*participant, ns);
  const auto timeout = WaitFromArgs(args, 10.0);
  std::string state, message;
  for (const auto& step : steps) {
    const runtime::LifecycleClient::Answer answer = client.Send(component, step, timeout);
    const bool ok = answer.success;
    state = answer.state;
    message = answer.message;
    if (is_state && state == target) break;
    if (!ok && !is_state) {
      std::cerr << component << ": " << step << " refused: " << message << " (state " << state
                << ")\n";
      return 1;
    }
  }
  if (is_state && state != target) {
    std::cerr << component << ": not " << target << " (state " << state << ": " << message << ")\n";
    return 1;
  }
  std::cout << component << ": " << state << "\n";
  return 0;
}

std::vector<OptionSpec> With(std::vector<OptionSpec> options) {
  for (auto& o : DdsOptions()) options.push_back(o);
  return options;
}

}  // namespace

std::vector<CommandSpec> DdsCommands() {
  return {
      {"topics", "list the topics on the DDS domain with their types", "", false,
       With({{"wait-s", "S", "how long to listen for endpoints (default 2)", false, 0, 3600}}),
       "Prints one line per topic: the DDS name (rt/<namespace>/<name>), the type, and how many\n"
       "writers and readers were seen.",
       RunTopics},
      {"echo", "print the samples of a topic as JSON lines", "TOPIC", true,
       With({{"count", "N", "exit after N samples (exit 1 if fewer arrive in time)", false, 0,
              std::numeric_limits<double>::infinity()},
             {"timeout-s", "S", "give up after S seconds (default 10 with --count)", false, 0.001,
              std::numeric_limits<double>::infinity()},
             {"type", "TYPE", "the DDS type name, instead of finding it by discovery"},
             {"wait-s", "S", "how long discovery may take (default 5)", false, 0, 3600}}),
       "TOPIC is a ROS 2 name (/robot1/zenith/pose) or a DDS one (rt/robot1/zenith/pose). Images\n"
       "are printed without their pixels.",
       RunEcho},
      {"lifecycle", "drive a component through its lifecycle", "NAME TRANSITION|STATE", true,
       With({{"namespace", "NS", "the robot namespace of the component's container"},
             {"wait-s", "S", "how long to wait for each answer (default 10)", false, 0, 3600}}),
       "A transition (configure, activate, deactivate, cleanup, shutdown) is sent as is; a state\n"
       "(active, inactive, unconfigured, finalized) is reached through the transitions that lead\n"
       "to it. Prints the component's state; exits 1 when the transition is refused.",
       RunLifecycle},
  };
}

}  // namespace zenith::cli
