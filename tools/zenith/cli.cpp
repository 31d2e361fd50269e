#include "cli.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace zenith::cli {

namespace {

// "1 to 12", "at least 1", "at most 3600".
std::string RangeText(const OptionSpec& o) {
  const auto number = [](double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  };
  if (!std::isfinite(o.max)) return "at least " + number(o.min);
  if (!std::isfinite(o.min)) return "at most " + number(o.max);
  return number(o.min) + " to " + number(o.max);
}

}  // namespace

ParsedArgs::ParsedArgs(const CommandSpec& spec, const std::vector<std::string>& argv)
    : spec_(spec) {
  bool options_done = false;
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& arg = argv[i];
    if (options_done || arg.size() < 2 || arg.rfind("--", 0) != 0) {
      if (!options_done && arg.size() > 1 && arg[0] == '-' && arg != "-") {
        throw UsageError("unknown option '" + arg + "' (options are spelled --name)");
      }
      if (spec.positional_name.empty()) throw UsageError("unexpected argument '" + arg + "'");
      positionals_.push_back(arg);
      continue;
    }
    if (arg == "--") {
      options_done = true;
      continue;
    }
    std::string name = arg.substr(2), value;
    bool has_inline_value = false;
    if (const auto eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      has_inline_value = true;
    }
    if (name == "help") {
      help_ = true;
      return;
    }
    const OptionSpec* option = nullptr;
    for (const auto& o : spec.options) {
      if (o.name == name) option = &o;
    }
    if (!option) throw UsageError("unknown option '--" + name + "'");
    if (option->value_name.empty()) {
      if (has_inline_value) throw UsageError("option '--" + name + "' takes no value");
    } else if (!has_inline_value) {
      if (i + 1 >= argv.size())
        throw UsageError("option '--" + name + "' needs a value " + option->value_name);
      value = argv[++i];
    }
    if (option->Bounded()) {
      const double v = ParseDouble("--" + name, value);
      if (!(v >= option->min && v <= option->max))
        throw UsageError("--" + name + ": expected " + RangeText(*option) + ", got " + value);
    }
    values_.emplace_back(name, value);
  }
  for (const auto& o : spec.options) {
    if (o.required && !Has(o.name)) throw UsageError("missing required option '--" + o.name + "'");
  }
  if (spec.positional_required && positionals_.empty()) {
    throw UsageError("missing " + spec.positional_name);
  }
}

bool ParsedArgs::Has(const std::string& name) const {
  for (const auto& [n, v] : values_) {
    if (n == name) return true;
  }
  return false;
}

std::optional<std::string> ParsedArgs::GetOptional(const std::string& name) const {
  std::optional<std::string> last;
  for (const auto& [n, v] : values_) {
    if (n == name) last = v;
  }
  return last;
}

std::string ParsedArgs::Get(const std::string& name) const {
  auto value = GetOptional(name);
  if (!value) throw UsageError("missing option '--" + name + "'");
  return *value;
}

std::string ParsedArgs::GetOr(const std::string& name, const std::string& fallback) const {
  return GetOptional(name).value_or(fallback);
}

long long ParsedArgs::GetInt(const std::string& name, long long fallback) const {
  const auto value = GetOptional(name);
  return value ? ParseInt("--" + name, *value) : fallback;
}

double ParsedArgs::GetDouble(const std::string& name, double fallback) const {
  const auto value = GetOptional(name);
  return value ? ParseDouble("--" + name, *value) : fallback;
}

long long ParseInt(const std::string& option, const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(text.c_str(), &end, 0);
  if (text.empty() || *end != '\0' || errno == ERANGE) {
    throw UsageError(option + ": expected an integer, got '" + text + "'");
  }
  return v;
}

double ParseDouble(const std::string& option, const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v)) {
    throw UsageError(option + ": expected a finite number, got '" + text + "'");
  }
  return v;
}

std::string HelpText(const CommandSpec& spec) {
  std::ostringstream out;
  out << "usage: zenith " << spec.name;
  for (const auto& o : spec.options) {
    const std::string text = "--" + o.name + (o.value_name.empty() ? "" : " " + o.value_name);
    out << " " << (o.required ? text : "[" + text + "]");
  }
  if (!spec.positional_name.empty()) out << " " << spec.positional_name;
  out << "\n\n" << spec.summary << "\n";
  if (!spec.options.empty()) {
    out << "\noptions:\n";
    for (const auto& o : spec.options) {
      std::string left = "  --" + o.name + (o.value_name.empty() ? "" : " " + o.value_name);
      if (left.size() < 26)
        left.resize(26, ' ');
      else
        left += "\n" + std::string(26, ' ');
      out << left << o.help << (o.Bounded() ? " [" + RangeText(o) + "]" : "") << "\n";
    }
    out << "  --help                  print this help and exit\n";
  }
  if (!spec.description.empty()) out << "\n" << spec.description << "\n";
  return out.str();
}

}  // namespace zenith::cli
