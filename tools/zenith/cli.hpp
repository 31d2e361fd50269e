// The zenith command line: subcommands declared as data, parsed in one place.
#pragma once

#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace zenith::cli {

// A mistake in how the command was called; main prints it with a pointer to --help.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct OptionSpec {
  std::string name;        // without the leading dashes
  std::string value_name;  // empty for a flag that takes no value
  std::string help;
  bool required = false;
  // A number's range, checked where the value is parsed (--name: expected MIN to MAX);
  // the default, unbounded, takes any value.
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();

  bool Bounded() const { return std::isfinite(min) || std::isfinite(max); }
};

class ParsedArgs;

struct CommandSpec {
  std::string name;             // "detect", "landmark print", ...
  std::string summary;          // one line for `zenith --help`
  std::string positional_name;  // empty when the command takes no positional argument
  bool positional_required = false;
  std::vector<OptionSpec> options;
  std::string description;  // further paragraphs for `zenith NAME --help`
  int (*run)(const ParsedArgs&) = nullptr;
};

class ParsedArgs {
 public:
  ParsedArgs(const CommandSpec& spec, const std::vector<std::string>& argv);

  bool Has(const std::string& name) const;
  std::string Get(const std::string& name) const;  // required or present
  std::optional<std::string> GetOptional(const std::string& name) const;
  std::string GetOr(const std::string& name, const std::string& fallback) const;
  long long GetInt(const std::string& name, long long fallback) const;
  double GetDouble(const std::string& name, double fallback) const;
  const std::vector<std::string>& positionals() const { return positionals_; }
  bool help_requested() const { return help_; }

 private:
  const CommandSpec& spec_;
  std::vector<std::pair<std::string, std::string>> values_;
  std::vector<std::string> positionals_;
  bool help_ = false;
};

std::string HelpText(const CommandSpec& spec);

// Every command, defined in commands/*.cpp.
std::vector<CommandSpec> AllCommands();

// Number parsing with errors that name the option.
long long ParseInt(const std::string& option, const std::string& text);
double ParseDouble(const std::string& option, const std::string& text);

}  // namespace zenith::cli
