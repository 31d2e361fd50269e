// The component model (ARCHITECTURE.md): ROS 2's managed lifecycle, declared parameters
// and a registry by name, without ROS.
//
// States: unconfigured, inactive, active, finalized. Transitions: configure
// (unconfigured -> inactive), activate (inactive -> active), deactivate (active ->
// inactive), cleanup (inactive -> unconfigured), shutdown (any -> finalized). A callback
// answers success (the transition happens), failure (the state stays) or error (the
// component is finalized). Parameters are validated before activation; a bad value
// refuses the activation with a message naming the parameter.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "zenith/runtime/context.hpp"
#include "zenith/runtime/parameters.hpp"
#include "zenith/runtime/status.hpp"

namespace zenith::runtime {

enum class State { kUnconfigured, kInactive, kActive, kFinalized };
enum class Transition { kConfigure, kActivate, kDeactivate, kCleanup, kShutdown };
enum class Result { kSuccess, kFailure, kError };

const char* ToString(State state);
const char* ToString(Transition transition);
const char* ToString(Result result);
std::optional<Transition> ParseTransition(const std::string& text);

class Component {
 public:
  explicit Component(std::string name) : name_(std::move(name)) {}
  virtual ~Component() = default;
  Component(const Component&) = delete;
  Component& operator=(const Component&) = delete;

  const std::string& name() const { return name_; }
  // Safe to read from any thread; it changes only in Apply.
  State state() const { return state_; }
  Parameters& parameters() { return parameters_; }
  const Parameters& parameters() const { return parameters_; }
  // The host's participant, namespace and channels; set by the container before
  // configure (tests may bind their own).
  void Bind(ComponentContext context) { context_ = std::move(context); }
  const ComponentContext& context() const { return context_; }
  // The bound participant; throws InputError naming the component when there is none.
  dds::Participant& participant() const;
  // What the component is doing (rates, counts, the last error) as named values; the
  // container publishes it on rt/diagnostics and, as text, with the component's state.
  virtual StatusReport Status() const { return {}; }
  // What stopped the component's work while it is active (its worker thread ended by an
  // exception); empty while it works. The container deactivates a component with a fault
  // and reports it (launch file: on_fault).
  virtual std::string Fault() const { return ""; }

  // Runs the transition's callback by the rules above. An invalid transition for the
  // current state is a failure with a message; a callback that throws is an error.
  Result Apply(Transition transition, std::string* message);

 protected:
  virtual Result OnConfigure(std::string*) { return Result::kSuccess; }
  virtual Result OnActivate(std::string*) { return Result::kSuccess; }
  virtual Result OnDeactivate(std::string*) { return Result::kSuccess; }
  virtual Result OnCleanup(std::string*) { return Result::kSuccess; }
  virtual Result OnShutdown(std::string*) { return Result::kSuccess; }
  // Checks beyond types and ranges (e.g. two parameters that must agree); called before
  // activation. The default accepts.
  virtual bool ValidateParameters(std::string*) const { return true; }

 private:
  std::string name_;
  std::atomic<State> state_{State::kUnconfigured};
  Parameters parameters_;
  ComponentContext context_;
};

// Components by registered type name ("zenith::LocalizerComponent"), as ROS 2's
// component container loads them.
class Registry {
 public:
  using Factory = std::function<std::unique_ptr<Component>(const std::string& instance_name)>;
  static Registry& Instance();
  bool Register(const std::string& type_name, Factory factory);
  // nullptr when the type is not registered.
  std::unique_ptr<Component> Create(const std::string& type_name,
                                    const std::string& instance_name) const;
  std::vector<std::string> TypeNames() const;

 private:
  std::map<std::string, Factory> factories_;
};

}  // namespace zenith::runtime

// Registers Class (a qualified name is fine) under type_name when the library holding it
// is loaded.
#define ZENITH_RUNTIME_CONCAT_(a, b) a##b
#define ZENITH_RUNTIME_CONCAT(a, b) ZENITH_RUNTIME_CONCAT_(a, b)
#define ZENITH_REGISTER_COMPONENT(Class, type_name)                                                \
  namespace {                                                                                      \
  const bool ZENITH_RUNTIME_CONCAT(zenith_registered_component_, __LINE__) =                       \
      ::zenith::runtime::Registry::Instance().Register(type_name,                                  \
                                                       [](const std::string& instance) {           \
                                                         return std::make_unique<Class>(instance); \
                                                       });                                         \
  }
