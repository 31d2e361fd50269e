// The emulated sensor's flash: its committed parameters in a small YAML file, so that they
// survive a restart as a StarGazer's survive a power cycle.
//   format: zenith-stargazer-parameters/1
//   parameters: {BaudRate: "115200", MarkHeight: "2500", MarkMode: Map, ...}
#pragma once

#include <map>
#include <string>

namespace zenith::stargazer {

inline constexpr const char* kParametersFormat = "zenith-stargazer-parameters/1";

// Throws InputError naming the file and line. Values are checked by Emulator::Restore.
std::map<std::string, std::string> LoadParameters(const std::string& path);
// Written atomically (WriteFileAtomic). Throws InputError on failure.
void SaveParameters(const std::string& path, const std::map<std::string, std::string>& values);

}  // namespace zenith::stargazer
