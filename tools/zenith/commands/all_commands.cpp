#include "commands.hpp"

namespace zenith::cli {

std::vector<CommandSpec> AllCommands() {
  std::vector<CommandSpec> all;
  for (auto group :
       {CalibrateCommands, DetectCommands, LocalizeCommands, LandmarkCommands, MapCommands,
        SimulateCommands, SelfCheckCommands, DdsCommands, MonitorCommands, FleetCommands,
        CalibrationRequestCommands, SecurityCommands, StarGazerCommands}) {
    for (auto& command : group()) all.push_back(std::move(command));
  }
  return all;
}

}  // namespace zenith::cli
