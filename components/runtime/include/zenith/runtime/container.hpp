// The component container (ROS 2's component_container, without ROS): reads a launch
// file, loads the component libraries, creates the components by registered type name,
// gives them one participant, namespace and set of in-process channels, brings them up,
// serves lifecycle commands over DDS, and takes them down in reverse order.
//
// Launch file (YAML):
//   container:
//     name: demo                 # for messages
//     domain_id: 0
//     dds_config: $(dirname)/../cyclonedds-loopback.xml   # optional
//     namespace: robot1          # the robot's: topics rt/robot1/...
//     autostart: active          # active (default), inactive or unconfigured
//     allow_remote_shutdown: false  # cleanup and shutdown over DDS (default refused)
//     on_fault: deactivate       # a component whose worker died: deactivate (default)
//                                # or exit (the container stops, exit status 3)
//     stop_timeout_s: 10         # after SIGINT/SIGTERM, exit (status 4) if the components
//                                # have not stopped by then
//   libraries: [zenith_components]   # names (lib<name>.so on the search path) or paths
//   components:
//     - type: zenith::CameraComponent
//       name: camera
//       autostart: inactive      # optional, overrides the container's
//       parameters: {source: sim, frame_rate_hz: 30}
// `$(dirname)` is the launch file's folder; `$(env NAME)` an environment variable (an
// error when unset) and `$(env NAME fallback)` one with a fallback.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "zenith/dds/ros_graph.hpp"
#include "zenith/runtime/component.hpp"
#include "zenith/runtime/component_runner.hpp"
#include "zenith/runtime/diagnostics.hpp"
#include "zenith/runtime/lifecycle_endpoint.hpp"

namespace zenith::runtime {

struct LaunchComponent {
  std::string type;
  std::string name;
  std::string parameters_yaml;  // the component's `parameters` mapping as YAML text
  std::string autostart;        // empty: the container's
};

struct LaunchFile {
  std::string source;  // the file name, for messages
  std::string name = "zenith_container";
  int domain_id = 0;
  std::string dds_config;  // a path, or empty for Cyclone's defaults / CYCLONEDDS_URI
  std::string ros_namespace;
  std::string autostart = "active";
  bool allow_remote_shutdown = false;
  std::string on_fault = "deactivate";  // or "exit"
  double stop_timeout_s = 10.0;
  std::vector<std::string> libraries;
  std::vector<LaunchComponent> components;
};

// Throws InputError naming the file, line and key.
LaunchFile ParseLaunchFile(const std::string& yaml_text, const std::string& source_name,
                           const std::string& launch_dir);
LaunchFile LoadLaunchFile(const std::string& path);

// Loads a component library so that its components register themselves. `library` is a
// path (it contains '/') or a name found as lib<name>.so in `search_dirs`. Throws
// InputError with the loader's reason and the folders searched.
void LoadComponentLibrary(const std::string& library, const std::vector<std::string>& search_dirs);
// Where component libraries are looked up by name: $ZENITH_COMPONENT_PATH (colon-separated),
// ../lib beside the running executable (an installed tree), and the build tree.
std::vector<std::string> ComponentLibraryDirs();

class Container {
 public:
  // `library_dirs`: where library names are looked up.
  Container(LaunchFile launch, std::vector<std::string> library_dirs);
  ~Container();
  Container(const Container&) = delete;
  Container& operator=(const Container&) = delete;

  // Loads the libraries, creates every component, loads its parameters, joins the DDS
  // domain. Throws InputError (unknown type, bad parameter, ...), naming the component.
  void Load();
  // Brings every component to its autostart state, in launch order. Returns one message
  // per transition that did not succeed; the other components still start.
  std::vector<std::string> Start();
  // Serves lifecycle commands and publishes each component's status every
  // `status_period` (its state with the status as text, and every component's report on
  // rt/diagnostics), until `stop` is set; calls `on_status` (if set) at the same times.
  // A component with a fault (its worker died) is deactivated and its state published
  // with result "error" and the fault; with `on_fault: exit` Spin then returns.
  // Every component's transitions and status run on its own thread (ComponentRunner):
  // one that blocks is reported busy, and the others, lifecycle and health carry on.
  void Spin(const std::atomic<bool>& stop,
            std::chrono::milliseconds status_period = std::chrono::milliseconds(2000),
            const std::function<void()>& on_status = {});
  // Healthy: every component at least in the state it was launched to (active >
  // inactive > unconfigured), none finalized and none in a transition for over 10 s.
  // `report` gets a line per component: "<name> <state> (launched <autostart>): <its
  // status>" (or how long its transition has been running).
  bool Healthy(std::string* report) const;
  // Every component's report as published on rt/diagnostics: its status with its state,
  // WARN while it is below the state it was launched to or in a long transition, ERROR
  // with a fault or finalized.
  std::vector<ComponentReport> Reports() const;
  // Runs a transition of the named component and waits for it (after the one under way);
  // a failure naming the component when there is none of that name.
  Result Apply(const std::string& component, Transition transition, std::string* message);
  // Whether Spin returned because of a fault (on_fault: exit): the process exits 3.
  bool faulted() const { return faulted_; }
  // Deactivates, cleans up and shuts down every component, last first. Idempotent.
  void Stop();

  const LaunchFile& launch() const { return launch_; }
  std::vector<Component*> components() const;

 private:
  struct Hosted {
    std::unique_ptr<Component> component;
    std::unique_ptr<LifecycleEndpoint> endpoint;
    std::unique_ptr<ComponentRunner> runner;  // after the component: its thread ends first
    std::string autostart;
    std::string fault_reported;  // the fault last reported, until it clears
  };
  // Reports (and deactivates) components whose work stopped with a fault; true when the
  // container must stop for it (on_fault: exit).
  bool HandleFaults();
  bool faulted_ = false;
  LaunchFile launch_;
  std::vector<std::string> library_dirs_;
  ComponentContext context_;
  std::unique_ptr<dds::RosGraph> graph_;  // ros_discovery_info; outlives the components
  std::unique_ptr<DiagnosticsWriter> diagnostics_;
  std::vector<Hosted> hosted_;
};

}  // namespace zenith::runtime
