// Lifecycle control and component state over DDS (ROS 2 services do not interoperate
// across DDS vendors, so a pair of topics correlated by request id stands in):
//   rt/<ns>/zenith/lifecycle        LifecycleCommand   (component, transition, request id)
//   rt/<ns>/zenith/component_state  ComponentState     (state, result, message, request id)
// A command for another component is ignored; a malformed one (unknown transition, empty
// strings) is answered with result "failure" and a message, and the component carries on.
// cleanup and shutdown are refused (result "failure", naming the launch file key) unless
// the container allows them from outside: a finalized component cannot come back without
// a restart. Every command is logged with the identity of the writer that sent it.
// The endpoint runs nothing itself: a transition goes to an executor (in a container, the
// component's own thread, ComponentRunner), which may answer at once that it is busy.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "zenith/dds/types.hpp"
#include "zenith/runtime/component.hpp"

namespace zenith::runtime {

class LifecycleEndpoint {
 public:
  // Called when a transition ends, on whichever thread ran it.
  using Done = std::function<void(Result, const std::string& message, State now)>;
  // Runs `transition` now or later and calls `done` when it has ended, or calls `done` at
  // once with a failure when it cannot run it (busy with another).
  using Executor = std::function<void(Transition, Done done)>;

  // log: where each remote command and its outcome is written (one line each). Without an
  // executor, transitions run on the caller of Poll (Component::Apply). The endpoint reads
  // only the component's name and state, which never block.
  LifecycleEndpoint(const dds::Participant& participant, const std::string& ros_namespace,
                    Component& component, bool allow_remote_shutdown,
                    std::function<void(const std::string&)> log, Executor executor = {});

  // Takes the commands that arrived and hands this component's to the executor; returns
  // how many were for it. Each is answered, when it ends or at once when refused.
  int Poll();
  // Publishes a state (request id 0: not an answer), e.g. after a transition of its own.
  void PublishState(State state, Result result = Result::kSuccess, const std::string& message = "",
                    std::uint64_t request_id = 0);

  static std::string CommandTopic(const std::string& ros_namespace);
  static std::string StateTopic(const std::string& ros_namespace);

 private:
  Component& component_;
  bool allow_remote_shutdown_;
  std::function<void(const std::string&)> log_;
  Executor executor_;
  dds::Topic<zenith_msgs_msg_dds__LifecycleCommand_> command_topic_;
  dds::Topic<zenith_msgs_msg_dds__ComponentState_> state_topic_;
  dds::Reader<zenith_msgs_msg_dds__LifecycleCommand_> commands_;
  dds::Writer<zenith_msgs_msg_dds__ComponentState_> states_;
};

}  // namespace zenith::runtime
