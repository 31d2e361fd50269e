// The lifecycle state machine and the registry of component types.
#include "zenith/runtime/component.hpp"
#include "zenith/io/error.hpp"

namespace zenith::runtime {

const char* ToString(State s) {
  switch (s) {
    case State::kUnconfigured:
      return "unconfigured";
    case State::kInactive:
      return "inactive";
    case State::kActive:
      return "active";
    case State::kFinalized:
      return "finalized";
  }
  return "unknown";
}

const char* ToString(Transition t) {
  switch (t) {
    case Transition::kConfigure:
      return "configure";
    case Transition::kActivate:
      return "activate";
    case Transition::kDeactivate:
      return "deactivate";
    case Transition::kCleanup:
      return "cleanup";
    case Transition::kShutdown:
      return "shutdown";
  }
  return "unknown";
}

const char* ToString(Result r) {
  switch (r) {
    case Result::kSuccess:
      return "success";
    case Result::kFailure:
      return "failure";
    case Result::kError:
      return "error";
  }
  return "unknown";
}

std::optional<Transition> ParseTransition(const std::string& text) {
  for (Transition t : {Transition::kConfigure, Transition::kActivate, Transition::kDeactivate,
                       Transition::kCleanup, Transition::kShutdown}) {
    if (text == ToString(t)) return t;
  }
  return std::nullopt;
}

Result Component::Apply(Transition t, std::string* message) {
  std::string local;
  std::string& why = message ? *message : local;
  why.clear();
  struct Rule {
    State from;
    State to;
    Result (Component::*callback)(std::string*);
  };
  Rule rule{};
  switch (t) {
    case Transition::kConfigure:
      rule = {State::kUnconfigured, State::kInactive, &Component::OnConfigure};
      break;
    case Transition::kActivate:
      rule = {State::kInactive, State::kActive, &Component::OnActivate};
      break;
    case Transition::kDeactivate:
      rule = {State::kActive, State::kInactive, &Component::OnDeactivate};
      break;
    case Transition::kCleanup:
      rule = {State::kInactive, State::kUnconfigured, &Component::OnCleanup};
      break;
    case Transition::kShutdown:
      rule = {state_.load(), State::kFinalized, &Component::OnShutdown};
      break;
  }
  if (state_ == State::kFinalized || state_ != rule.from) {
    why = std::string("cannot ") + ToString(t) + " from " + ToString(state_.load());
    return Result::kFailure;
  }
  if (t == Transition::kActivate && !ValidateParameters(&why)) return Result::kFailure;
  Result result;
  try {
    result = (this->*rule.callback)(&why);
  } catch (const std::exception& e) {
    why = std::string(ToString(t)) + " threw: " + e.what();
    result = Result::kError;
  }
  if (result == Result::kSuccess) state_ = rule.to;
  if (result == Result::kError) state_ = State::kFinalized;
  return result;
}

dds::Participant& Component::participant() const {
  if (!context_.participant)
    throw InputError("component '" + name_ + "': no DDS participant bound");
  return *context_.participant;
}

Registry& Registry::Instance() {
  static Registry registry;
  return registry;
}

bool Registry::Register(const std::string& type_name, Factory factory) {
  return factories_.emplace(type_name, std::move(factory)).second;
}

std::unique_ptr<Component> Registry::Create(const std::string& type_name,
                                            const std::string& instance_name) const {
  const auto it = factories_.find(type_name);
  return it == factories_.end() ? nullptr : it->second(instance_name);
}

std::vector<std::string> Registry::TypeNames() const {
  std::vector<std::string> names;
  for (const auto& [name, factory] : factories_) names.push_back(name);
  return names;
}

}  // namespace zenith::runtime
