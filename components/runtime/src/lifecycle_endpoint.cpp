#include "zenith/runtime/lifecycle_endpoint.hpp"

#include <chrono>
#include <vector>

namespace zenith::runtime {

std::string LifecycleEndpoint::CommandTopic(const std::string& ns) {
  return dds::RosTopicName(ns, "zenith/lifecycle");
}
std::string LifecycleEndpoint::StateTopic(const std::string& ns) {
  return dds::RosTopicName(ns, "zenith/component_state");
}

LifecycleEndpoint::LifecycleEndpoint(const dds::Participant& participant, const std::string& ns,
                                     Component& component)
    : component_(component),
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
  };
  std::vector<Command> mine;
  commands_.TakeEach(
      [&](const zenith_msgs_msg_dds__LifecycleCommand_& c, const dds_sample_info_t&) {
        // Strings from the wire may be null in a malformed sample.
        if (!c.component_name || component_.name() != c.component_name) return;
        mine.push_back({c.request_id, c.transition ? c.transition : ""});
      });
  for (const auto& c : mine) {
    const auto transition = ParseTransition(c.transition);
    if (!transition) {
      PublishState(Result::kFailure,
                   "unknown transition '" + c.transition +
                       "' (configure, activate, deactivate, cleanup, shutdown)",
                   c.request_id);
      continue;
    }
    std::string message;
    const Result result = component_.Apply(*transition, &message);
    PublishState(result, message, c.request_id);
  }
  return static_cast<int>(mine.size());
}

}  // namespace zenith::runtime
