#include <yaml-cpp/yaml.h>

#include <cmath>
#include <sstream>

#include "zenith/io/error.hpp"
#include "zenith/runtime/component.hpp"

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

namespace {

const char* TypeName(const ParameterValue& v) {
  switch (v.index()) {
    case 0:
      return "bool";
    case 1:
      return "integer";
    case 2:
      return "number";
    default:
      return "string";
  }
}

std::string WithArticle(const ParameterValue& v) {
  return (v.index() == 1 ? "an " : "a ") + std::string(TypeName(v));
}

std::string ToText(const ParameterValue& v) {
  std::ostringstream out;
  std::visit([&](const auto& x) { out << x; }, v);
  return out.str();
}

}  // namespace

void Parameters::Declare(ParameterSpec spec) {
  if (values_.count(spec.name)) throw InputError("parameter '" + spec.name + "' declared twice");
  values_[spec.name] = {spec.default_value};
  specs_.push_back(std::move(spec));
}

const Parameters::Entry& Parameters::Find(const std::string& name) const {
  const auto it = values_.find(name);
  if (it == values_.end()) throw InputError("parameter '" + name + "' is not declared");
  return it->second;
}

void Parameters::Set(const std::string& name, const ParameterValue& value) {
  const ParameterSpec* spec = nullptr;
  for (const auto& s : specs_) {
    if (s.name == name) spec = &s;
  }
  if (!spec) throw InputError("unknown parameter '" + name + "'");
  ParameterValue v = value;
  // An integer where a number is declared is fine.
  if (spec->default_value.index() == 2 && v.index() == 1)
    v = static_cast<double>(std::get<std::int64_t>(v));
  if (v.index() != spec->default_value.index()) {
    throw InputError("parameter '" + name + "': expected " + WithArticle(spec->default_value) +
                     ", got " + WithArticle(value) + " (" + ToText(value) + ")");
  }
  if (v.index() == 1 || v.index() == 2) {
    const double x =
        v.index() == 1 ? static_cast<double>(std::get<std::int64_t>(v)) : std::get<double>(v);
    if (!std::isfinite(x) || (spec->min && x < *spec->min) || (spec->max && x > *spec->max)) {
      std::ostringstream why;
      why << "parameter '" << name << "': " << ToText(v) << " is outside ["
          << (spec->min ? *spec->min : -INFINITY) << ", " << (spec->max ? *spec->max : INFINITY)
          << "]";
      throw InputError(why.str());
    }
  }
  values_[name].value = v;
}

void Parameters::LoadYaml(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(source + ": not valid YAML (" + e.msg + ")");
  }
  if (root.IsNull()) return;
  if (!root.IsMap()) throw InputError(source + ": parameters must be a mapping of name: value");
  for (const auto& entry : root) {
    if (!entry.first.IsScalar())
      throw InputError(source + ":" + std::to_string(entry.first.Mark().line + 1) +
                       ": a parameter's name must be a name, not a list or mapping");
    const std::string name = entry.first.Scalar();
    const YAML::Node& node = entry.second;
    const std::string where = source + ":" + std::to_string(node.Mark().line + 1) + ": ";
    if (!node.IsScalar())
      throw InputError(where + "parameter '" + name + "': expected a single value");
    ParameterValue value;
    bool b = false;
    long long i = 0;
    double d = 0;
    const std::string& s = node.Scalar();
    if (node.Tag() != "!" && YAML::convert<long long>::decode(node, i) &&
        s.find_first_of(".eE") == std::string::npos) {
      value = static_cast<std::int64_t>(i);
    } else if (node.Tag() != "!" && YAML::convert<double>::decode(node, d)) {
      value = d;
    } else if (node.Tag() != "!" && YAML::convert<bool>::decode(node, b)) {
      value = b;
    } else {
      value = s;
    }
    try {
      Set(name, value);
    } catch (const InputError& e) {
      // A string where a string is declared may look like a number ("0012"): accept it.
      const ParameterSpec* spec = nullptr;
      for (const auto& sp : specs_) spec = sp.name == name ? &sp : spec;
      if (spec && spec->default_value.index() == 3) {
        Set(name, s);
        continue;
      }
      throw InputError(where + e.what());
    }
  }
}

std::string Parameters::Describe() const {
  std::ostringstream out;
  for (const auto& s : specs_) {
    out << s.name << " (" << TypeName(s.default_value) << ", default " << ToText(s.default_value);
    if (s.min || s.max)
      out << ", range [" << (s.min ? *s.min : -INFINITY) << ", " << (s.max ? *s.max : INFINITY)
          << "]";
    out << "): " << s.description << "\n";
  }
  return out.str();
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
