// A component's declared parameters (ARCHITECTURE.md): a type, a default, a description
// and what is allowed (a range for numbers, a list of choices), checked on every set, so
// that a bad value is refused with a message naming the parameter before the component
// ever reads it.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace zenith::runtime {

using ParameterValue = std::variant<bool, std::int64_t, double, std::string>;

struct ParameterSpec {
  ParameterSpec(std::string parameter, ParameterValue default_to, std::string text,
                std::optional<double> lowest = std::nullopt,
                std::optional<double> highest = std::nullopt)
      : name(std::move(parameter)),
        default_value(std::move(default_to)),
        description(std::move(text)),
        min(lowest),
        max(highest) {}
  // The only values allowed (a string or integer parameter), e.g.
  //   Declare(ParameterSpec("source", std::string("sim"), "...").OneOf({"aravis", "sim"}));
  ParameterSpec& OneOf(std::initializer_list<const char*> values);
  ParameterSpec& OneOf(std::initializer_list<std::int64_t> values);

  std::string name;
  ParameterValue default_value;
  std::string description;
  std::optional<double> min;  // numbers only
  std::optional<double> max;
  std::vector<ParameterValue> choices;  // empty: any value of the type (and range)
};

// Declared parameters with types, defaults, ranges, choices and descriptions. Setting an
// undeclared parameter, a value of another type, one out of range or not among the choices
// throws InputError naming it, and changes nothing.
class Parameters {
 public:
  // Throws InputError when the name is declared twice or the default is not allowed.
  void Declare(ParameterSpec spec);
  void Set(const std::string& name, const ParameterValue& value);
  // A YAML mapping of name: value (the component's section of a launch file); all of it or,
  // on the first error, none of it.
  void LoadYaml(const std::string& yaml_text, const std::string& source_name);
  template <typename T>
  T Get(const std::string& name) const {
    return std::get<T>(Find(name));
  }
  const std::vector<ParameterSpec>& specs() const { return specs_; }
  // One line per parameter: name, type, default, range or choices, text.
  std::string Describe() const;

 private:
  const ParameterSpec* Spec(const std::string& name) const;
  const ParameterValue& Find(const std::string& name) const;
  // The value as it will be stored (an integer given for a number becomes one); throws.
  ParameterValue Checked(const ParameterSpec& spec, const ParameterValue& value) const;
  std::vector<ParameterSpec> specs_;
  std::map<std::string, ParameterValue> values_;
};

}  // namespace zenith::runtime
