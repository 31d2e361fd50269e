// One component's own thread: every transition and every read of its status and fault runs
// there, one at a time, so a component whose callback blocks holds up only itself. The
// container's thread (lifecycle commands, states, health) never calls into a component: it
// hands transitions over (a component already in one answers "busy") and reads the last
// snapshot, which says how long a transition has been running.
#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "zenith/dds/dds.hpp"
#include "zenith/runtime/component.hpp"

namespace zenith::runtime {

class ComponentRunner {
 public:
  // Called on the component's thread when a transition ends: its result, message and the
  // state it left the component in.
  using Done = std::function<void(Result, const std::string& message, State now)>;

  struct Snapshot {
    State state = State::kUnconfigured;
    StatusReport status;                // Component::Status(), at most `status_period` old
    std::string fault;                  // Component::Fault()
    std::optional<Transition> running;  // the transition under way, if any
    double running_s = 0;               // for how long
    // The status with the state and what the runner knows: ERROR with the fault, WARN
    // ("busy: deactivate for 12.3 s") while a transition runs.
    StatusReport Report() const;
    std::string Describe() const { return Report().ToText(); }
  };

  // `graph` (may be null): the ROS 2 graph the component's endpoints are listed in, as
  // node `ros_namespace`/name.
  ComponentRunner(Component& component, dds::EndpointListener* graph, std::string ros_namespace,
                  std::chrono::milliseconds status_period = std::chrono::milliseconds(250));
  // Waits for the transition under way, if any, then ends the thread.
  ~ComponentRunner();
  ComponentRunner(const ComponentRunner&) = delete;
  ComponentRunner& operator=(const ComponentRunner&) = delete;

  // Hands a transition to the component's thread and returns at once; false (and `done`
  // is not called) when one is under way or waiting: `busy` says which and since when.
  bool Submit(Transition transition, Done done, std::string* busy);
  // Runs a transition and waits for it (after the one under way, if any).
  Result Run(Transition transition, std::string* message);
  Snapshot Read() const;

 private:
  void Loop();
  void Refresh(bool with_status);

  Component& component_;
  dds::EndpointListener* graph_;
  const std::string ros_namespace_;
  const std::chrono::milliseconds status_period_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  struct Task {
    Transition transition = Transition::kConfigure;
    Done done;
  };
  std::optional<Task> task_;  // waiting or running
  bool running_ = false;
  std::chrono::steady_clock::time_point running_since_;
  bool quit_ = false;
  Snapshot snapshot_;
  std::thread thread_;  // last: started when everything above is ready
};

}  // namespace zenith::runtime
