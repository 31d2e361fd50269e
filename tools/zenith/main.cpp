// zenith: one executable, many subcommands (FORMATS.md, "Command line").
// Exit status: 0 success, 1 runtime error (bad file, bad data), 2 usage error.
#include <algorithm>
#include <exception>
#include <iostream>
#include <opencv2/core/utils/logger.hpp>
#include <string>
#include <vector>

#include "cli.hpp"
#include "zenith/runtime/memory.hpp"
#include "zenith/version.hpp"

namespace {

void PrintOverview(std::ostream& out, const std::vector<zenith::cli::CommandSpec>& commands) {
  out << "usage: zenith COMMAND [options] [arguments]\n\n"
         "Indoor localization from ceiling landmarks.\n\ncommands:\n";
  // One column for the names, two spaces wider than the longest.
  std::size_t width = 0;
  for (const auto& c : commands) width = std::max(width, c.name.size());
  for (const auto& c : commands) {
    std::string left = "  " + c.name;
    left.resize(width + 4, ' ');
    out << left << c.summary << "\n";
  }
  out << "\n`zenith COMMAND --help` describes one command; `zenith --version` prints the "
         "version.\n";
}

}  // namespace

int main(int argc, char** argv) {
  using namespace zenith::cli;
  // Errors reach the user as one line each from zenith itself, not as OpenCV's log.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  zenith::runtime::TuneHeapForFrames();  // frames churn the heap (zenith/runtime/memory.hpp)
  const std::vector<CommandSpec> commands = AllCommands();
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    PrintOverview(std::cout, commands);
    return args.empty() ? 2 : 0;
  }
  if (args[0] == "--version") {
    std::cout << "zenith " << zenith::kVersion << "\n";
    return 0;
  }
  // Longest match on the leading words: "landmark print" before "landmark".
  const CommandSpec* command = nullptr;
  std::size_t words = 0;
  for (const auto& c : commands) {
    const std::size_t n = c.name.find(' ') == std::string::npos ? 1 : 2;
    if (args.size() < n) continue;
    const std::string candidate = n == 1 ? args[0] : args[0] + " " + args[1];
    if (candidate == c.name && n > words) {
      command = &c;
      words = n;
    }
  }
  if (!command) {
    bool is_group = false;
    for (const auto& c : commands) is_group = is_group || c.name.rfind(args[0] + " ", 0) == 0;
    if (is_group) {
      std::cerr << "zenith " << args[0] << ": expected a subcommand:";
      for (const auto& c : commands) {
        if (c.name.rfind(args[0] + " ", 0) == 0)
          std::cerr << " " << c.name.substr(args[0].size() + 1);
      }
      std::cerr << "\n";
    } else {
      std::cerr << "zenith: unknown command '" << args[0] << "' (see zenith --help)\n";
    }
    return 2;
  }
  args.erase(args.begin(), args.begin() + static_cast<std::ptrdiff_t>(words));
  try {
    const ParsedArgs parsed(*command, args);
    if (parsed.help_requested()) {
      std::cout << HelpText(*command);
      return 0;
    }
    return command->run(parsed);
  } catch (const UsageError& e) {
    std::cerr << "zenith " << command->name << ": " << e.what() << " (see zenith " << command->name
              << " --help)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "zenith " << command->name << ": error: " << e.what() << "\n";
    return 1;
  }
}
