// Lifecycle commands and their answers.
#include "zenith/runtime/lifecycle_client.hpp"

#include "zenith/io/error.hpp"
#include "zenith/runtime/lifecycle_endpoint.hpp"

namespace zenith::runtime {

using Clock = std::chrono::steady_clock;

LifecycleClient::LifecycleClient(const dds::Participant& participant,
                                 const std::string& ros_namespace)
    : commands_(participant, LifecycleEndpoint::CommandTopic(ros_namespace),
                dds::QosProfile::kCommand),
      states_(participant, LifecycleEndpoint::StateTopic(ros_namespace), dds::QosProfile::kCommand),
      random_(std::random_device{}()) {}

LifecycleClient::Answer LifecycleClient::Send(const std::string& component,
                                              const std::string& transition,
                                              std::chrono::milliseconds timeout) {
  const std::uint64_t id = random_() | 1;
  zenith_msgs_msg_dds__LifecycleCommand_ command{};
  command.header.frame_id = const_cast<char*>("");
  command.request_id = id;
  command.component_name = const_cast<char*>(component.c_str());
  command.transition = const_cast<char*>(transition.c_str());
  const auto end = Clock::now() + timeout;
  // Both directions matched before the command goes out (once: a transition must not be
  // applied twice), or the answer could be lost.
  while (commands_.Matched() == 0 || states_.Matched() == 0) {
    if (Clock::now() > end)
      throw InputError("component '" + component + "': no container serves " +
                       commands_.topic_name() + " (is it running on this domain and namespace?)");
    states_.Wait(std::chrono::milliseconds(50));
  }
  commands_.Write(command);
  while (Clock::now() < end) {
    bool answered = false;
    Answer answer;
    states_.Wait(std::chrono::milliseconds(50));
    states_.TakeEach([&](const zenith_msgs_msg_dds__ComponentState_& s, const dds_sample_info_t&) {
      if (s.request_id != id) return;
      answered = true;
      answer.success = s.result && std::string(s.result) == "success";
      answer.state = s.state ? s.state : "";
      answer.message = s.message ? s.message : "";
    });
    if (answered) return answer;
  }
  throw InputError("component '" + component + "': no answer on " + states_.topic_name() +
                   " within " + std::to_string(timeout.count()) +
                   " ms (is its container running on this domain and namespace?)");
}

}  // namespace zenith::runtime
