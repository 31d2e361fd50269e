// One function per group of subcommands; cli.cpp's AllCommands() concatenates them.
#pragma once

#include <vector>

#include "cli.hpp"
#include "zenith/detect/detector.hpp"

namespace zenith::cli {

std::vector<CommandSpec> LandmarkCommands();
std::vector<CommandSpec> DetectCommands();
std::vector<CommandSpec> SimulateCommands();
std::vector<CommandSpec> SelfCheckCommands();

// A detector configured from --map, --calib and --type.
detect::Detector MakeDetectorFromArgs(const ParsedArgs& args);

}  // namespace zenith::cli
