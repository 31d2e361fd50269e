#include "zenith/runtime/lifecycle_endpoint.hpp"

#include <chrono>
#include <utility>
#include <vector>

namespace zenith::runtime {

std::string LifecycleEndpoint::CommandTopic(const std::string& ns) {
  return dds::RosTopicName(ns, "zenith/lifecycle");
}
std::string LifecycleEndpoint::StateTopic(const std::string& ns) {
  return dds::RosTopicName(ns, "zenith/component_state");
}

LifecycleEndpoint::LifecycleEndpoint(const dds::Participant& participant, const std::string& ns,
                                     Component& component, bool allow_remote_shutdown,
                                     std::function<void(const std::string&)> log)
    : component_(component),
      allow_remote_shutdown_(allow_remote_shutdown),
      log_(std::move(log)),
      command_topic_(participant, CommandTopic(ns)),
      state_topic_(participant, StateTopic(ns)),
      commands_(participant, command_topic_, dds::QosProfile::kCommand),
      states_(participant, state_topic_, dds::QosProfile::kCommand) {}

void LifecycleEndpoint::PublishState(Result result, const std::string& message,
                                     std::uint64_t request_id) {
  zenith_msgs_msg_dds__ComponentState_ state{};
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  state.header.stamp.sec =
      static_cast<int32_t>(std::chrono::duration_cast<std::chrono::seconds>(now).count());
  state.header.stamp.nanosec = static_cast<uint32_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(now).count() % 1000000000);
  state.header.frame_id = const_cast<char*>("");
  state.component_name = const_cast<char*>(component_.name().c_str());
  state.state = const_cast<char*>(ToString(component_.state()));
  state.request_id = request_id;
  state.result = const_cast<char*>(ToString(result));
  state.message = const_cast<char*>(message.c_str());
  states_.Write(state);
}

int LifecycleEndpoint::Poll() {
  struct Command {
    std::uint64_t request_id;
    std::string transition;
    std::string writer;
  };
  std::vector<Command> mine;
  commands_.TakeEach(
      [&](const zenith_msgs_msg_dds__LifecycleCommand_& c, const dds_sample_info_t& info) {
        // Strings from the wire may be null in a malformed sample.
        if (!c.component_name || component_.name() != c.component_name) return;
        mine.push_back({c.request_id, c.transition ? c.transition : "", commands_.WriterOf(info)});
      });
  for (const auto& c : mine) {
    const auto transition = ParseTransition(c.transition);
    Result result = Result::kFailure;
    std::string message;
    if (!transition) {
      message = "unknown transition '" + c.transition.substr(0, 64) +
                "' (configure, activate, deactivate, cleanup, shutdown)";
    } else if (!allow_remote_shutdown_ &&
               (*transition == Transition::kCleanup || *transition == Transition::kShutdown)) {
      message = std::string(ToString(*transition)) +
                " over DDS refused: the launch file does not allow it (container: "
                "allow_remote_shutdown: true)";
    } else {
      result = component_.Apply(*transition, &message);
    }
    if (log_)
      log_("lifecycle: " + component_.name() + " " +
           (transition ? ToString(*transition) : "'" + c.transition.substr(0, 64) + "'") +
           " (request " + std::to_string(c.request_id) + ") from " + c.writer + ": " +
           ToString(result) + (message.empty() ? "" : ", " + message) + "; now " +
           ToString(component_.state()));
    PublishState(result, message, c.request_id);
  }
  return static_cast<int>(mine.size());
}

}  // namespace zenith::runtime
