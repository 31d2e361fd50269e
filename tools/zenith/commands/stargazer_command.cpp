// zenith stargazer: the StarGazer serial emulator next to a running robot, for sites that
// keep their own process layout. It hosts a zenith::StarGazerSerialComponent (input: dds)
// in this process: the robot's poses from rt/<ns>/zenith/pose, the map from the map topic
// (or a file), the camera mount from the robot file; bytes to a serial device or a
// pseudo-terminal, until SIGINT or SIGTERM.
#include <iostream>

#include "commands.hpp"
#include "dds_cli.hpp"
#include "zenith/io/error.hpp"
#include "zenith/runtime/container.hpp"

namespace zenith::cli {

namespace {

int RunStarGazer(const ParsedArgs& args) {
  runtime::LaunchFile launch;
  launch.source = "zenith stargazer";
  launch.name = "stargazer";
  launch.domain_id = DomainFromArgs(args);
  if (args.Has("dds-config")) launch.dds_config = args.Get("dds-config");
  launch.ros_namespace = args.Get("namespace");
  launch.libraries = {"zenith_components"};
  // Each option is the component parameter of the same name (dashes as underscores).
  std::string parameters = "{input: dds";
  for (const char* option : {"device", "baud-rate", "dialect", "angle-sign", "rate-hz", "version",
                             "flash-delay-s", "height-calc-s", "robot", "map"}) {
    if (!args.Has(option)) continue;
    std::string name = option;
    for (char& c : name) c = c == '-' ? '_' : c;
    const bool text = name == "device" || name == "dialect" || name == "version" ||
                      name == "robot" || name == "map";
    const bool integer = name == "baud_rate" || name == "angle_sign";
    // Numbers are checked here, so that they reach the component as numbers.
    const std::string value = text      ? YamlQuoted(args.Get(option))
                              : integer ? std::to_string(args.GetInt(option, 0))
                                        : std::to_string(args.GetDouble(option, 0));
    parameters += ", " + name + ": " + value;
  }
  launch.components.push_back(
      {"zenith::StarGazerSerialComponent", "stargazer", parameters + "}", "active"});

  int statuses = 0;
  const bool quiet = args.Has("quiet");
  const auto report = [](runtime::Container& container) {
    std::string text;
    container.Healthy(&text);
    std::cerr << text << std::flush;
  };
  return HostComponents(
      launch, "zenith stargazer", 1e9,
      [&](runtime::Container& container) {
        if (!quiet && ++statuses % 5 == 0) report(container);  // every 10 s
      },
      report);
}

}  // namespace

std::vector<CommandSpec> StarGazerCommands() {
  std::vector<OptionSpec> options = {
      {"device", "PATH",
       "serial device (/dev/ttyUSB0), or pty:PATH for a pseudo-terminal linked at PATH", true},
      {"namespace", "NS", "the robot whose poses to report (rt/<NS>/zenith/pose)", true},
      {"robot", "FILE", "robot file with the camera mount (default: camera at the base origin)"},
      {"map", "FILE", "landmark map file (default: the map on rt/zenith/landmark_map)"},
      {"dialect", "D", "two_id (default; firmware 03.x) or single_id (2.09)"},
      {"baud-rate", "B", "line rate at start (default 115200)"},
      {"angle-sign", "S", "-1 (default, clockwise as the real sensor) or 1"},
      {"rate-hz", "R", "measurement cycles per second (default 10)"},
      {"version", "TEXT", "what a read of Version answers"},
      {"flash-delay-s", "S", "SetEnd / Reset to ParameterUpdate (default 0.5)"},
      {"height-calc-s", "S", "HeightCalc duration (default 2)"},
      {"quiet", "", "no status every 10 s"}};
  for (auto& o : DdsOptions()) options.push_back(o);
  return {{"stargazer", "speak the Hagisonic StarGazer serial protocol for a running robot", "",
           false, options,
           "Runs the StarGazer emulator (STARGAZER_SERIAL.md) on a serial device or a\n"
           "pseudo-terminal, fed by the robot's poses over DDS, until SIGINT or SIGTERM.\n"
           "Robot software written for a StarGazer reads the device unchanged.",
           RunStarGazer}};
}

}  // namespace zenith::cli
