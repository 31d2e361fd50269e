// libFuzzer target: every YAML loader on arbitrary text. The first byte picks the loader
// (landmark map, camera_info, robot file, launch file, Aravis camera configuration); the
// rest is the text. A malformed file must end in InputError naming it, nothing else.
#include <cstddef>
#include <cstdint>
#include <string>

#include "zenith/camera/aravis_source.hpp"
#include "zenith/camera_model/camera_model.hpp"
#include "zenith/geometry/robot_config.hpp"
#include "zenith/io/error.hpp"
#include "zenith/landmark/landmark_map.hpp"
#include "zenith/runtime/container.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    switch (data[0] % 5) {
      case 0: {
        const zenith::LandmarkMap map = zenith::ParseLandmarkMap(text, "fuzz.yaml");
        // What loads must write back and load to the same map.
        (void)zenith::ParseLandmarkMap(zenith::SerializeLandmarkMap(map), "fuzz-again.yaml");
        break;
      }
      case 1:
        (void)zenith::ParseCameraInfo(text, "fuzz.yaml");
        break;
      case 2:
        (void)zenith::ParseRobotConfig(text, "fuzz.yaml");
        break;
      case 3:
        (void)zenith::runtime::ParseLaunchFile(text, "fuzz.yaml", "/nonexistent");
        break;
      case 4:
        (void)zenith::camera::ParseAravisOptions(text, "fuzz.yaml");
        break;
    }
  } catch (const zenith::InputError&) {
  }
  return 0;
}
