#include "zenith/runtime/container.hpp"

#include <dlfcn.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <thread>

#include "zenith/io/error.hpp"
#include "zenith/io/files.hpp"
#include "zenith/runtime/memory.hpp"

namespace zenith::runtime {

namespace {

// $(dirname) and $(env NAME [fallback]) in the launch text.
std::string Substitute(const std::string& text, const std::string& source,
                       const std::string& launch_dir) {
  std::string out;
  std::size_t line = 1;
  for (std::size_t i = 0; i < text.size();) {
    if (text[i] == '\n') ++line;
    if (text.compare(i, 2, "$(") != 0) {
      out += text[i++];
      continue;
    }
    // The matching ')': substitutions nest ($(env A $(dirname)/x)).
    std::size_t close = i + 2;
    for (int depth = 1; close < text.size(); ++close) {
      if (text[close] == '(') ++depth;
      if (text[close] == ')' && --depth == 0) break;
    }
    if (close >= text.size())
      throw InputError(source + ":" + std::to_string(line) + ": unterminated '$('");
    std::istringstream words(Substitute(text.substr(i + 2, close - i - 2), source, launch_dir));
    std::string verb, name, fallback;
    words >> verb >> name;
    std::getline(words >> std::ws, fallback);
    if (verb == "dirname" && name.empty()) {
      out += launch_dir;
    } else if (verb == "env" && !name.empty()) {
      const char* value = std::getenv(name.c_str());
      if (!value && fallback.empty())
        throw InputError(source + ":" + std::to_string(line) + ": environment variable " + name +
                         " is not set (give a fallback: $(env " + name + " VALUE))");
      out += value ? value : fallback;
    } else {
      throw InputError(source + ":" + std::to_string(line) + ": unknown substitution '" +
                       text.substr(i, close - i + 1) + "' (expected $(dirname) or $(env NAME))");
    }
    i = close + 1;
  }
  return out;
}

// A transition running longer than this makes the container unhealthy.
constexpr double kStuckTransitionS = 10.0;

std::string Where(const std::string& source, const YAML::Node& node) {
  return source + ":" + std::to_string(node.Mark().line + 1) + ": ";
}

std::string ScalarOr(const YAML::Node& map, const char* key, const std::string& fallback,
                     const std::string& source) {
  const YAML::Node node = map[key];
  if (!node || node.IsNull()) return fallback;
  if (!node.IsScalar()) throw InputError(Where(source, node) + "'" + key + "' must be a value");
  return node.Scalar();
}

void CheckAutostart(const std::string& value, const std::string& where) {
  if (value != "active" && value != "inactive" && value != "unconfigured")
    throw InputError(where + "autostart: expected active, inactive or unconfigured, got '" + value +
                     "'");
}

void CheckKeys(const YAML::Node& map, const std::set<std::string>& known, const std::string& what,
               const std::string& source) {
  for (const auto& entry : map) {
    if (!entry.first.IsScalar())
      throw InputError(Where(source, entry.first) + "a key must be a name, in " + what);
    const std::string key = entry.first.Scalar();
    if (!known.count(key)) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw InputError(Where(source, entry.first) + "unknown key '" + key + "' in " + what +
                       " (expected " + list + ")");
    }
  }
}

}  // namespace

LaunchFile ParseLaunchFile(const std::string& yaml_text, const std::string& source,
                           const std::string& launch_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(Substitute(yaml_text, source, launch_dir));
  } catch (const YAML::Exception& e) {
    throw InputError(source + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML (" + e.msg +
                     ")");
  }
  if (!root.IsMap())
    throw InputError(source + ": expected a mapping with container, libraries and components");
  CheckKeys(root, {"container", "libraries", "components"}, "the launch file", source);
  LaunchFile launch;
  launch.source = source;
  if (const YAML::Node c = root["container"]) {
    if (!c.IsMap()) throw InputError(Where(source, c) + "'container' must be a mapping");
    CheckKeys(c,
              {"name", "domain_id", "dds_config", "namespace", "autostart", "allow_remote_shutdown",
               "on_fault", "stop_timeout_s"},
              "container", source);
    launch.name = ScalarOr(c, "name", launch.name, source);
    const std::string domain = ScalarOr(c, "domain_id", "0", source);
    char* end = nullptr;
    const long d = std::strtol(domain.c_str(), &end, 10);
    if (domain.empty() || *end || d < 0 || d > 229)
      throw InputError(Where(source, c["domain_id"]) +
                       "domain_id: expected an integer in [0, 229], got '" + domain + "'");
    launch.domain_id = static_cast<int>(d);
    launch.dds_config = ScalarOr(c, "dds_config", "", source);
    launch.ros_namespace = ScalarOr(c, "namespace", "", source);
    launch.autostart = ScalarOr(c, "autostart", launch.autostart, source);
    CheckAutostart(launch.autostart, Where(source, c));
    const std::string remote = ScalarOr(c, "allow_remote_shutdown", "false", source);
    if (remote != "true" && remote != "false")
      throw InputError(Where(source, c["allow_remote_shutdown"]) +
                       "allow_remote_shutdown: expected true or false, got '" + remote + "'");
    launch.allow_remote_shutdown = remote == "true";
    const std::string timeout = ScalarOr(c, "stop_timeout_s", "10", source);
    char* timeout_end = nullptr;
    launch.stop_timeout_s = std::strtod(timeout.c_str(), &timeout_end);
    if (timeout.empty() || *timeout_end || !(launch.stop_timeout_s > 0) ||
        launch.stop_timeout_s > 600)
      throw InputError(Where(source, c["stop_timeout_s"]) +
                       "stop_timeout_s: expected seconds in (0, 600], got '" + timeout + "'");
    launch.on_fault = ScalarOr(c, "on_fault", launch.on_fault, source);
    if (launch.on_fault != "deactivate" && launch.on_fault != "exit")
      throw InputError(Where(source, c["on_fault"]) +
                       "on_fault: expected deactivate or exit, got '" + launch.on_fault + "'");
  }
  if (const YAML::Node libs = root["libraries"]) {
    if (!libs.IsSequence())
      throw InputError(Where(source, libs) + "'libraries' must be a list of names or paths");
    for (const auto& l : libs) {
      if (!l.IsScalar()) throw InputError(Where(source, l) + "a library must be a name or path");
      launch.libraries.push_back(l.Scalar());
    }
  }
  const YAML::Node components = root["components"];
  if (!components || !components.IsSequence() || components.size() == 0)
    throw InputError(source + ": 'components' must be a non-empty list");
  std::set<std::string> names;
  for (const auto& c : components) {
    if (!c.IsMap())
      throw InputError(Where(source, c) + "a component must be a mapping with type and name");
    CheckKeys(c, {"type", "name", "parameters", "autostart"}, "a component", source);
    LaunchComponent entry;
    entry.type = ScalarOr(c, "type", "", source);
    entry.name = ScalarOr(c, "name", "", source);
    if (entry.type.empty() || entry.name.empty())
      throw InputError(Where(source, c) + "a component needs 'type' and 'name'");
    if (!names.insert(entry.name).second)
      throw InputError(Where(source, c) + "component name '" + entry.name + "' is used twice");
    entry.autostart = ScalarOr(c, "autostart", "", source);
    if (!entry.autostart.empty()) CheckAutostart(entry.autostart, Where(source, c));
    if (const YAML::Node p = c["parameters"]) {
      if (!p.IsMap() && !p.IsNull())
        throw InputError(Where(source, p) + "'parameters' of '" + entry.name +
                         "' must be a mapping of name: value");
      YAML::Emitter emitter;
      emitter << p;
      entry.parameters_yaml = emitter.c_str();
    }
    launch.components.push_back(std::move(entry));
  }
  return launch;
}

LaunchFile LoadLaunchFile(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
  return ParseLaunchFile(ReadFile(path), path, dir);
}

void LoadComponentLibrary(const std::string& library, const std::vector<std::string>& dirs) {
  std::vector<std::string> candidates;
  if (library.find('/') != std::string::npos) {
    candidates.push_back(library);
  } else {
    for (const auto& d : dirs) candidates.push_back(d + "/lib" + library + ".so");
  }
  std::string reasons;
  for (const auto& path : candidates) {
    // Never unloaded: the components' code and their registrations live as long as the
    // process.
    if (dlopen(path.c_str(), RTLD_NOW | RTLD_GLOBAL)) return;
    const char* why = dlerror();
    reasons += "\n  " + path + ": " + (why ? why : "unknown error");
  }
  throw InputError("cannot load component library '" + library + "'" +
                   (candidates.empty() ? std::string(" (no folders to search)") : reasons));
}

std::vector<std::string> ComponentLibraryDirs() {
  std::vector<std::string> dirs;
  if (const char* path = std::getenv("ZENITH_COMPONENT_PATH")) {
    std::stringstream in(path);
    std::string dir;
    while (std::getline(in, dir, ':'))
      if (!dir.empty()) dirs.push_back(dir);
  }
  char exe[4096];
  const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n > 0) {
    std::string self(exe, static_cast<std::size_t>(n));
    dirs.push_back(self.substr(0, self.find_last_of('/')) + "/../lib");  // bin/ next to lib/
  }
  dirs.push_back(ZENITH_COMPONENT_BUILD_DIR);
  return dirs;
}

Container::Container(LaunchFile launch, std::vector<std::string> library_dirs)
    : launch_(std::move(launch)), library_dirs_(std::move(library_dirs)) {}

Container::~Container() { Stop(); }

void Container::Load() {
  for (const auto& library : launch_.libraries) LoadComponentLibrary(library, library_dirs_);
  context_.ros_namespace = launch_.ros_namespace;
  context_.participant = std::make_shared<dds::Participant>(
      launch_.domain_id, launch_.dds_config.empty() ? "" : "file://" + launch_.dds_config,
      launch_.name);
  graph_ = std::make_unique<dds::RosGraph>(*context_.participant);
  try {
    diagnostics_ = std::make_unique<DiagnosticsWriter>(*context_.participant);
  } catch (const std::exception& e) {
    // A keystore made before rt/diagnostics was granted: the components run all the same,
    // their reports still in component_state and the health file.
    std::cerr << launch_.name << ": not publishing rt/diagnostics: " << e.what() << std::endl;
  }
  for (const auto& entry : launch_.components) {
    std::unique_ptr<Component> component = Registry::Instance().Create(entry.type, entry.name);
    if (!component) {
      std::string known;
      for (const auto& t : Registry::Instance().TypeNames())
        known += (known.empty() ? "" : ", ") + t;
      throw InputError(launch_.source + ": component '" + entry.name + "': unknown type '" +
                       entry.type + "' (registered: " + (known.empty() ? "none" : known) +
                       "; is its library listed under 'libraries'?)");
    }
    try {
      component->parameters().LoadYaml(entry.parameters_yaml, "parameters");
    } catch (const InputError& e) {
      throw InputError(launch_.source + ": component '" + entry.name + "': " + e.what());
    }
    component->Bind(context_);
    // Each component is a node of the ROS 2 graph: its endpoints are listed under it.
    graph_->AddNode(launch_.ros_namespace, entry.name);
    const dds::NodeScope scope(*graph_, launch_.ros_namespace, entry.name);
    Hosted hosted;
    hosted.runner =
        std::make_unique<ComponentRunner>(*component, graph_.get(), launch_.ros_namespace);
    hosted.endpoint = std::make_unique<LifecycleEndpoint>(
        *context_.participant, launch_.ros_namespace, *component, launch_.allow_remote_shutdown,
        [name = launch_.name](const std::string& line) {
          std::cerr << name << ": " << line << std::endl;
        },
        [runner = hosted.runner.get()](Transition t, const LifecycleEndpoint::Done& done) {
          std::string busy;
          if (!runner->Submit(t, done, &busy)) done(Result::kFailure, busy, runner->Read().state);
        });
    hosted.autostart = entry.autostart.empty() ? launch_.autostart : entry.autostart;
    hosted.component = std::move(component);
    hosted_.push_back(std::move(hosted));
  }
}

std::vector<std::string> Container::Start() {
  std::vector<std::string> failures;
  for (auto& h : hosted_) {
    std::vector<Transition> steps;
    if (h.autostart != "unconfigured") steps.push_back(Transition::kConfigure);
    if (h.autostart == "active") steps.push_back(Transition::kActivate);
    for (const Transition t : steps) {
      std::string message;
      const Result result = h.runner->Run(t, &message);
      h.endpoint->PublishState(h.component->state(), result, message);
      if (result != Result::kSuccess) {
        failures.push_back(h.component->name() + ": " + ToString(t) + " " + ToString(result) +
                           (message.empty() ? "" : ": " + message));
        break;
      }
    }
  }
  return failures;
}

void Container::Spin(const std::atomic<bool>& stop, std::chrono::milliseconds status_period,
                     const std::function<void()>& on_status) {
  auto next_status = std::chrono::steady_clock::now();
  while (!stop) {
    // Lifecycle commands go to each component's own thread: nothing here waits for one.
    for (auto& h : hosted_) h.endpoint->Poll();
    if (HandleFaults()) {
      faulted_ = true;
      return;
    }
    if (std::chrono::steady_clock::now() >= next_status) {
      next_status += status_period;
      for (auto& h : hosted_) {
        const ComponentRunner::Snapshot s = h.runner->Read();
        h.endpoint->PublishState(s.state, Result::kSuccess, s.Describe());
      }
      if (diagnostics_) diagnostics_->Write(Reports());
      if (on_status) on_status();
    }
    ReleaseFreedMemory();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

bool Container::HandleFaults() {
  bool stop = false;
  for (auto& h : hosted_) {
    const ComponentRunner::Snapshot s = h.runner->Read();
    if (s.fault.empty() || s.fault == h.fault_reported) {
      if (s.fault.empty()) h.fault_reported.clear();
      continue;
    }
    const std::string name = h.component->name();
    const std::string fault = "worker stopped: " + s.fault;
    const auto report = [this, endpoint = h.endpoint.get(), name](
                            Result result, const std::string& message, State now) {
      endpoint->PublishState(now, result, message);
      std::cerr << launch_.name << ": " << name << ": " << message << std::endl;
    };
    if (launch_.on_fault == "exit") {
      report(Result::kError, fault + "; the container stops (on_fault: exit)", s.state);
      stop = true;
    } else if (s.state != State::kActive) {
      report(Result::kError, fault, s.state);
    } else if (!h.runner->Submit(
                   Transition::kDeactivate,
                   [report, fault](Result result, const std::string& why, State now) {
                     report(Result::kError,
                            fault + "; " +
                                (result == Result::kSuccess ? "deactivated" : "deactivate failed") +
                                (why.empty() ? std::string() : " (" + why + ")"),
                            now);
                   },
                   nullptr)) {
      continue;  // a transition is under way: looked at again once it has ended
    }
    h.fault_reported = s.fault;
  }
  return stop;
}

Result Container::Apply(const std::string& component, Transition transition, std::string* message) {
  for (auto& h : hosted_) {
    if (h.component->name() != component) continue;
    const Result result = h.runner->Run(transition, message);
    h.endpoint->PublishState(h.component->state(), result, message ? *message : "");
    return result;
  }
  if (message) *message = "no component named '" + component + "'";
  return Result::kFailure;
}

void Container::Stop() {
  for (auto it = hosted_.rbegin(); it != hosted_.rend(); ++it) {
    Component& c = *it->component;
    for (const Transition t :
         {Transition::kDeactivate, Transition::kCleanup, Transition::kShutdown}) {
      const bool applies = (t == Transition::kDeactivate && c.state() == State::kActive) ||
                           (t == Transition::kCleanup && c.state() == State::kInactive) ||
                           (t == Transition::kShutdown && c.state() != State::kFinalized);
      if (!applies) continue;
      std::string message;
      const Result result = it->runner->Run(t, &message);
      it->endpoint->PublishState(c.state(), result, message);
    }
  }
}

namespace {

// active > inactive > unconfigured; finalized below all.
int Rank(State state) {
  switch (state) {
    case State::kUnconfigured:
      return 0;
    case State::kInactive:
      return 1;
    case State::kActive:
      return 2;
    case State::kFinalized:
      break;
  }
  return -1;
}
int LaunchedRank(const std::string& autostart) {
  return autostart == "active" ? 2 : autostart == "inactive" ? 1 : 0;
}

}  // namespace

bool Container::Healthy(std::string* report) const {
  bool healthy = !hosted_.empty();
  std::string lines;
  for (const auto& h : hosted_) {
    const ComponentRunner::Snapshot s = h.runner->Read();
    // A transition that has not returned for long is as bad as a wrong state.
    const bool stuck = s.running && s.running_s > kStuckTransitionS;
    healthy = healthy && !stuck && Rank(s.state) >= LaunchedRank(h.autostart);
    lines += h.component->name() + " " + ToString(s.state) + " (launched " + h.autostart +
             "): " + s.Describe() + "\n";
  }
  if (report) *report = lines;
  return healthy;
}

std::vector<ComponentReport> Container::Reports() const {
  std::vector<ComponentReport> reports;
  for (const auto& h : hosted_) {
    const ComponentRunner::Snapshot s = h.runner->Read();
    StatusReport report = s.Report();
    if (s.state == State::kFinalized)
      report.Raise(StatusReport::Level::kError, "finalized");
    else if (Rank(s.state) < LaunchedRank(h.autostart))
      report.Raise(StatusReport::Level::kWarn,
                   std::string("launched ") + h.autostart + ", now " + ToString(s.state));
    reports.push_back({dds::RosNodeName(launch_.ros_namespace, h.component->name()), launch_.name,
                       std::move(report)});
  }
  return reports;
}

std::vector<Component*> Container::components() const {
  std::vector<Component*> out;
  for (const auto& h : hosted_) out.push_back(h.component.get());
  return out;
}

}  // namespace zenith::runtime
