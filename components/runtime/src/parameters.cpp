#include "zenith/runtime/parameters.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <type_traits>

#include "zenith/io/error.hpp"

namespace zenith::runtime {

namespace {

template <typename T>
bool Holds(const ParameterValue& v) {
  return std::holds_alternative<T>(v);
}

const char* TypeName(const ParameterValue& v) {
  return std::visit(
      [](const auto& x) -> const char* {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, bool>) return "bool";
        if constexpr (std::is_same_v<T, std::int64_t>) return "integer";
        if constexpr (std::is_same_v<T, double>) return "number";
        return "string";
      },
      v);
}

std::string WithArticle(const ParameterValue& v) {
  return (Holds<std::int64_t>(v) ? "an " : "a ") + std::string(TypeName(v));
}

std::string ToText(const ParameterValue& v) {
  std::ostringstream out;
  std::visit([&](const auto& x) { out << x; }, v);
  return out.str();
}

std::string Quoted(const ParameterValue& v) {
  return Holds<std::string>(v) ? "'" + ToText(v) + "'" : ToText(v);
}

// "a, b or c"
std::string ChoicesText(const std::vector<ParameterValue>& choices) {
  std::string text;
  for (std::size_t i = 0; i < choices.size(); ++i)
    text += (i == 0 ? "" : i + 1 == choices.size() ? " or " : ", ") + ToText(choices[i]);
  return text;
}

std::string RangeText(const ParameterSpec& s) {
  std::ostringstream out;
  out << "[" << (s.min ? *s.min : -INFINITY) << ", " << (s.max ? *s.max : INFINITY) << "]";
  return out.str();
}

}  // namespace

ParameterSpec& ParameterSpec::OneOf(std::initializer_list<const char*> values) {
  choices.clear();
  for (const char* v : values) choices.emplace_back(std::string(v));
  return *this;
}

ParameterSpec& ParameterSpec::OneOf(std::initializer_list<std::int64_t> values) {
  choices.assign(values.begin(), values.end());
  return *this;
}

void Parameters::Declare(ParameterSpec spec) {
  if (values_.count(spec.name)) throw InputError("parameter '" + spec.name + "' declared twice");
  for (const auto& choice : spec.choices) {
    if (choice.index() != spec.default_value.index())
      throw InputError("parameter '" + spec.name + "': choice " + Quoted(choice) + " is " +
                       WithArticle(choice) + ", the parameter " + WithArticle(spec.default_value));
  }
  const ParameterValue value = Checked(spec, spec.default_value);  // a default that is allowed
  values_[spec.name] = value;
  specs_.push_back(std::move(spec));
}

const ParameterSpec* Parameters::Spec(const std::string& name) const {
  const auto it = std::find_if(specs_.begin(), specs_.end(),
                               [&](const ParameterSpec& s) { return s.name == name; });
  return it == specs_.end() ? nullptr : &*it;
}

const ParameterValue& Parameters::Find(const std::string& name) const {
  const auto it = values_.find(name);
  if (it == values_.end()) throw InputError("parameter '" + name + "' is not declared");
  return it->second;
}

ParameterValue Parameters::Checked(const ParameterSpec& spec, const ParameterValue& value) const {
  ParameterValue v = value;
  // An integer where a number is declared is fine.
  if (Holds<double>(spec.default_value) && Holds<std::int64_t>(v))
    v = static_cast<double>(std::get<std::int64_t>(v));
  if (v.index() != spec.default_value.index()) {
    throw InputError("parameter '" + spec.name + "': expected " + WithArticle(spec.default_value) +
                     ", got " + WithArticle(value) + " (" + ToText(value) + ")");
  }
  if (Holds<std::int64_t>(v) || Holds<double>(v)) {
    const double x = Holds<std::int64_t>(v) ? static_cast<double>(std::get<std::int64_t>(v))
                                            : std::get<double>(v);
    if (!std::isfinite(x) || (spec.min && x < *spec.min) || (spec.max && x > *spec.max))
      throw InputError("parameter '" + spec.name + "': " + ToText(v) + " is outside " +
                       RangeText(spec));
  }
  if (!spec.choices.empty() &&
      std::find(spec.choices.begin(), spec.choices.end(), v) == spec.choices.end())
    throw InputError("parameter '" + spec.name + "': expected " + ChoicesText(spec.choices) +
                     ", got " + Quoted(v));
  return v;
}

void Parameters::Set(const std::string& name, const ParameterValue& value) {
  const ParameterSpec* spec = Spec(name);
  if (!spec) throw InputError("unknown parameter '" + name + "'");
  values_[name] = Checked(*spec, value);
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
  std::map<std::string, ParameterValue> loaded;  // stored only when every entry is good
  for (const auto& entry : root) {
    if (!entry.first.IsScalar())
      throw InputError(source + ":" + std::to_string(entry.first.Mark().line + 1) +
                       ": a parameter's name must be a name, not a list or mapping");
    const std::string name = entry.first.Scalar();
    const YAML::Node& node = entry.second;
    const std::string where = source + ":" + std::to_string(node.Mark().line + 1) + ": ";
    if (!node.IsScalar())
      throw InputError(where + "parameter '" + name + "': expected a single value");
    const ParameterSpec* spec = Spec(name);
    if (!spec) throw InputError(where + "unknown parameter '" + name + "'");
    // A string parameter takes the text as written, even when it looks like a number
    // ("0012"); other types are read from it.
    const std::string& s = node.Scalar();
    ParameterValue value = s;
    bool b = false;
    long long i = 0;
    double d = 0;
    if (Holds<std::string>(spec->default_value) || node.Tag() == "!") {
      value = s;
    } else if (YAML::convert<long long>::decode(node, i) &&
               s.find_first_of(".eE") == std::string::npos) {
      value = static_cast<std::int64_t>(i);
    } else if (YAML::convert<double>::decode(node, d)) {
      value = d;
    } else if (YAML::convert<bool>::decode(node, b)) {
      value = b;
    }
    try {
      loaded[name] = Checked(*spec, value);
    } catch (const InputError& e) {
      throw InputError(where + e.what());
    }
  }
  for (auto& [name, value] : loaded) values_[name] = std::move(value);
}

std::string Parameters::Describe() const {
  std::ostringstream out;
  for (const auto& s : specs_) {
    out << s.name << " (" << TypeName(s.default_value) << ", default " << ToText(s.default_value);
    if (s.min || s.max) out << ", range " << RangeText(s);
    if (!s.choices.empty()) out << ", one of " << ChoicesText(s.choices);
    out << "): " << s.description << "\n";
  }
  return out.str();
}

}  // namespace zenith::runtime
