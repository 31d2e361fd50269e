#include "zenith/runtime/lifecycle_endpoint.hpp"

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
                                     std::function<void(const std::string&)> log, Executor executor)
    : component_(component),
      allow_remote_shutdown_(allow_remote_shutdown),
      log_(std::move(log)),
      executor_(std::move(executor)),
      command_topic_(participant, CommandTopic(ns)),
      state_topic_(participant, StateTopic(ns)),
      commands_(participant, command_topic_, dds::QosProfile::kCommand),
      states_(participant, state_topic_, dds::QosProfile::kCommand) {
  if (!executor_) {
    executor_ = [&component](Transition t, const Done& done) {
      std::string message;
      const Result result = component.Apply(t, &message);
      done(result, message, component.state());
    };
  }
}

void LifecycleEndpoint::PublishState(State state, Result result, const std::string& message,
                                     std::uint64_t request_id) {
  zenith_msgs_msg_dds__ComponentState_ sample{};
  sample.header.stamp = dds::StampNow();
  sample.header.frame_id = const_cast<char*>("");
  sample.component_name = const_cast<char*>(component_.name().c_str());
  sample.state = const_cast<char*>(ToString(state));
  sample.request_id = request_id;
  sample.result = const_cast<char*>(ToString(result));
  sample.message = const_cast<char*>(message.c_str());
  states_.Write(sample);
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
    const std::string what =
        transition ? ToString(*transition) : "'" + c.transition.substr(0, 64) + "'";
    // Answers the command and logs it, when its transition has ended or been refused.
    const Done answer = [this, c, what](Result result, const std::string& message, State now) {
      if (log_)
        log_("lifecycle: " + component_.name() + " " + what + " (request " +
             std::to_string(c.request_id) + ") from " + c.writer + ": " + ToString(result) +
             (message.empty() ? "" : ", " + message) + "; now " + ToString(now));
      PublishState(now, result, message, c.request_id);
    };
    if (!transition) {
      answer(Result::kFailure,
             "unknown transition " + what + " (configure, activate, deactivate, cleanup, shutdown)",
             component_.state());
    } else if (!allow_remote_shutdown_ &&
               (*transition == Transition::kCleanup || *transition == Transition::kShutdown)) {
      answer(Result::kFailure,
             what +
                 " over DDS refused: the launch file does not allow it (container: "
                 "allow_remote_shutdown: true)",
             component_.state());
    } else {
      executor_(*transition, answer);
    }
  }
  return static_cast<int>(mine.size());
}

}  // namespace zenith::runtime
