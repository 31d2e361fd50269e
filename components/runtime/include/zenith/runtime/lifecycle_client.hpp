// The other end of a LifecycleEndpoint (lifecycle_endpoint.hpp): sends a transition to a
// component of a namespace and waits for the answer with its request id. For zenith
// lifecycle and the web monitor's buttons.
#pragma once

#include <chrono>
#include <cstdint>
#include <random>
#include <string>

#include "zenith/dds/types.hpp"

namespace zenith::runtime {

class LifecycleClient {
 public:
  LifecycleClient(const dds::Participant& participant, const std::string& ros_namespace);

  struct Answer {
    bool success = false;  // the transition happened
    std::string state;     // the component's state after it
    std::string message;   // why not, when it did not
  };
  // Sends `transition` to `component` once both directions are matched and returns its
  // answer. InputError, naming the component and the topic, when no container serves the
  // namespace or none answers within `timeout`. Not for concurrent use.
  Answer Send(const std::string& component, const std::string& transition,
              std::chrono::milliseconds timeout);

 private:
  dds::Publisher<zenith_msgs_msg_dds__LifecycleCommand_> commands_;
  dds::Subscriber<zenith_msgs_msg_dds__ComponentState_> states_;
  std::mt19937_64 random_;
};

}  // namespace zenith::runtime
