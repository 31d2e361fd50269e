// zenith stargazer: the StarGazer serial emulator next to a running robot, for sites that
// keep their own process layout. It hosts a zenith::StarGazerSerialComponent (input: dds)
// in this process: the robot's poses from rt/<ns>/zenith/pose, the map from the map topic
// (or a file), the camera mount from the robot file; bytes to a serial device or a
// pseudo-terminal, until SIGINT or SIGTERM.
#include <atomic>
#include <csignal>
#include <iostream>

#include "commands.hpp"
#include "dds_cli.hpp"
#include "zenith/io/error.hpp"
#include "zenith/runtime/container.hpp"

namespace zenith::cli {

namespace {

std::atomic<bool> g_stop{false};
extern "C" void OnStopSignal(int) { g_stop = true; }

// A YAML scalar in double quotes (paths and names may hold ':' or spaces).
std::string Quoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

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
    const std::string value = text      ? Quoted(args.Get(option))
                              : integer ? std::to_string(args.GetInt(option, 0))
                                        : std::to_string(args.GetDouble(option, 0));
    parameters += ", " + name + ": " + value;
  }
  launch.components.push_back(
      {"zenith::StarGazerSerialComponent", "stargazer", parameters + "}", "active"});

  runtime::Container container(launch, runtime::ComponentLibraryDirs());
  container.Load();
  const auto failures = container.Start();
  if (!failures.empty()) {
    for (const auto& f : failures) std::cerr << "zenith stargazer: " << f << "\n";
    return 1;
  }
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  int statuses = 0;
  const bool quiet = args.Has("quiet");
  container.Spin(g_stop, std::chrono::milliseconds(2000), [&] {
    // Every 10 s, what the emulator is doing.
    if (!quiet && ++statuses % 5 == 0) {
      std::string report;
      container.Healthy(&report);
      std::cerr << report << std::flush;
    }
  });
  container.Stop();
  std::string report;
  container.Healthy(&report);
  std::cerr << report;
  return container.faulted() ? 3 : 0;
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
