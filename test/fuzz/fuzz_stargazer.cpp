// libFuzzer target: the StarGazer command parser and emulator on arbitrary host bytes. The
// input is cut into chunks, each led by a byte that says how long the clock advances
// before it (0-255 ms) and whether a fix arrives; the dialect comes from the first byte.
// Whatever the bytes, what goes out must be whole frames: STX, a type, printable ASCII
// without '~' or '`', ETX, at most 80 bytes, and never a measurement after CalcStop's
// acknowledgement until a CalcStart.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "zenith/stargazer/emulator.hpp"

namespace {

zenith::LandmarkMap SmallMap() {
  zenith::LandmarkMap map;
  map.reference_id = 2;
  for (int i = 0; i < 4; ++i) {
    zenith::MapLandmark l;
    l.id = 2 + 2 * i;
    l.x_m = 1.5 * (i % 2);
    l.y_m = 1.5 * (i / 2);
    l.z_m = 2.8;
    l.yaw_rad = 0.7 * i;
    map.landmarks.push_back(l);
  }
  return map;
}

void CheckFrame(const std::string& frame) {
  bool whole =
      frame.size() >= 3 && frame.size() <= 80 && frame.front() == '~' && frame.back() == '`';
  for (std::size_t i = 1; whole && i + 1 < frame.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(frame[i]);
    whole = c > 0x20 && c < 0x7f && c != '~' && c != '`';
  }
  if (!whole) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  using namespace zenith::stargazer;
  static const auto map = std::make_shared<const zenith::LandmarkMap>(SmallMap());
  EmulatorOptions options;
  options.dialect = data[0] & 1 ? Dialect::kSingleId : Dialect::kTwoId;
  options.flash_delay_s = 0.05;
  options.height_calc_s = 0.2;
  auto now = Clock::time_point{} + std::chrono::hours(1);
  Emulator emulator(options, now);
  emulator.SetMap(map);
  bool stopped = false;  // an acknowledged CalcStop not yet followed by CalcStart
  std::size_t i = 1;
  while (i < size) {
    const std::uint8_t lead = data[i++];
    now += std::chrono::milliseconds(lead);
    if (lead & 0x80) {
      SensorFix fix;
      fix.received = now;
      fix.located = lead & 0x40;
      fix.T_world_camera.translation() = Eigen::Vector3d(0.01 * lead, 0.3, 0.3);
      fix.landmark_ids = {2, 4, static_cast<int>(lead)};
      emulator.Offer(fix);
    }
    const std::size_t n = std::min<std::size_t>(size - i, 1 + (lead & 0x1f));
    emulator.Receive(std::string(reinterpret_cast<const char*>(data + i), n), now);
    i += n;
    for (const Outgoing& out : emulator.Poll(now)) {
      CheckFrame(out.bytes);
      if (out.bytes == "~!CalcStop`") stopped = true;
      if (out.bytes == "~!CalcStart`") stopped = false;
      // HeightCalc runs even when stopped (its Z frames); anything else measured is a bug.
      if (stopped && out.measurement && out.bytes.rfind("~^Z", 0) != 0 &&
          out.bytes != "~*DeadZone`")
        __builtin_trap();
    }
    (void)emulator.TakeLog();
  }
  return 0;
}
