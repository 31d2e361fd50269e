// One function per group of subcommands; cli.cpp's AllCommands() concatenates them.
#pragma once

#include <optional>
#include <vector>

#include "cli.hpp"
#include "json.hpp"
#include "zenith/detect/detector.hpp"

namespace zenith::cli {

std::vector<CommandSpec> LandmarkCommands();
std::vector<CommandSpec> CalibrateCommands();
std::vector<CommandSpec> DetectCommands();
std::vector<CommandSpec> LocalizeCommands();
std::vector<CommandSpec> MapCommands();
std::vector<CommandSpec> SimulateCommands();
std::vector<CommandSpec> SelfCheckCommands();
std::vector<CommandSpec> DdsCommands();
std::vector<CommandSpec> MonitorCommands();
std::vector<CommandSpec> FleetCommands();
std::vector<CommandSpec> CalibrationRequestCommands();
std::vector<CommandSpec> SecurityCommands();
std::vector<CommandSpec> StarGazerCommands();

// The landmark type named by --type (default "default"): from `map` when given, else a
// built-in type. Throws InputError / UsageError naming the type.
LandmarkType LandmarkTypeFromArgs(const ParsedArgs& args, const LandmarkMap* map);

// One detection as the JSON object of FORMATS.md.
json::Value DetectionJson(const detect::Detection& detection);
// Detections as a JSON array of those objects.
json::Value DetectionsJson(const std::vector<detect::Detection>& detections);

// A detector configured from --map, --calib and --type.
detect::Detector MakeDetectorFromArgs(const ParsedArgs& args);
// The same from a map and camera already loaded (either may be absent).
detect::Detector MakeDetector(const ParsedArgs& args, std::optional<LandmarkMap> map,
                              std::optional<CameraModel> camera);

}  // namespace zenith::cli
