// A Hagisonic StarGazer, emulated on Zenith's localization (STARGAZER_SERIAL.md): commands
// and parameters, acknowledgements byte for byte, result and DeadZone frames at the
// configured rate from the newest fix, SetEnd / Reset with their ParameterUpdate,
// HeightCalc and map building. Pure logic with the time passed in: the caller feeds the
// host's bytes and the localizer's fixes, and writes what Poll returns, whole frames in
// order, to the port.
//
// Output timing: a cycle is due every 1 / rate_hz. A fix that arrives within a quarter
// period before the cycle is due is reported at once (no added latency); when none has
// arrived half a period after, the cycle reports the newest fix if it is at most 1.5
// periods old, or DeadZone.
#pragma once

#include <Eigen/Geometry>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "zenith/landmark/landmark_map.hpp"
#include "zenith/stargazer/protocol.hpp"
#include "zenith/stargazer/records.hpp"

namespace zenith::stargazer {

using Clock = std::chrono::steady_clock;

struct EmulatorOptions {
  Dialect dialect = Dialect::kTwoId;
  // ANGLE = angle_sign * yaw: -1 counts clockwise as the real sensor does (four of the
  // five public driver families expect it); +1 for maru-n/pyStargazer sites.
  double angle_sign = -1.0;
  // Measurement cycles per second (the later guides' 10 Hz; the 2008 firmware ran 20).
  double rate_hz = 10.0;
  // What a read of Version answers; empty: 03.1008.11 (two_id) or 2.1601.08 (single_id).
  std::string version;
  // SetEnd and Reset: seconds until ParameterUpdate (the sensor writes its flash). Clients
  // wait 2 to 3 s at most, so at most 1.5.
  double flash_delay_s = 0.5;
  // HeightCalc: seconds of Z frames before the measured height is stored.
  double height_calc_s = 2.0;
  // Map building: one MAPID notification every this many seconds.
  double map_id_period_s = 0.3;

  bool IsValid(std::string* why) const;
};

// The localizer's outcome for one camera frame.
struct SensorFix {
  Clock::time_point received;      // when the fix reached the emulator
  std::int64_t frame_time_ns = 0;  // the camera frame's timestamp, carried to the output
  bool located = false;
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  std::vector<int> landmark_ids;  // landmarks of the map seen in this frame
};

// One whole frame for the host.
struct Outgoing {
  std::string bytes;
  // A result or DeadZone frame: the port may drop it when no one reads. Everything else
  // (acknowledgements, values, notifications) is kept.
  bool measurement = false;
  std::int64_t frame_time_ns = 0;  // measurements: the camera frame reported (0: none)
  int baud_after = 0;              // nonzero: set the port to this rate once this is out
};

struct EmulatorCounters {
  std::uint64_t results = 0;         // result frames
  std::uint64_t dead_zones = 0;      // DeadZone frames
  std::uint64_t accepted = 0;        // commands and reads answered
  std::uint64_t ignored = 0;         // well-formed frames left unanswered (unknown, malformed)
  std::uint64_t invalid_values = 0;  // writes acknowledged but not stored
};

class Emulator {
 public:
  // Throws InputError when the options are not valid.
  Emulator(EmulatorOptions options, Clock::time_point now);

  // The map records are computed on (landmark poses and heights; map building's order).
  void SetMap(std::shared_ptr<const LandmarkMap> map) { map_ = std::move(map); }
  // Bytes from the host, as they came.
  void Receive(std::string_view bytes, Clock::time_point now);
  // The newest fix; an older one not yet reported is replaced.
  void Offer(SensorFix fix);
  // Everything due by `now`, in the order it must go out.
  std::vector<Outgoing> Poll(Clock::time_point now);

  // What the emulator logged since the last call: ignored frames (and why), invalid values.
  std::vector<std::string> TakeLog();
  const EmulatorCounters& counters() const { return counters_; }
  const FrameReader::Counters& framing() const { return reader_.counters(); }
  bool calculating() const { return calculating_; }
  // A parameter's committed value ("" for an unknown name).
  std::string Committed(const std::string& name) const;
  // The committed parameters a sensor keeps in its flash (all but Version and MapMode), and
  // how many times they have changed (SetEnd, Reset, HeightCalc, map building): save them
  // when this moves.
  std::map<std::string, std::string> Stored() const;
  std::uint64_t commits() const { return commits_; }
  // Takes stored parameters back (after a restart); returns one message per name or value
  // that is not valid, which keeps its default.
  std::vector<std::string> Restore(const std::map<std::string, std::string>& stored);
  int baud_rate() const;

 private:
  enum class Mode { kNormal, kFlashWrite, kHeightCalc, kMapBuilding };

  void Handle(const Frame& frame, Clock::time_point now);
  void Ignore(const Frame& frame, const std::string& why);
  void Acknowledge(const Frame& frame, int baud_after = 0);
  void RunCommand(const std::string& name, const Frame& frame, Clock::time_point now);
  void StartFlashWrite(Clock::time_point now);
  void Cycle(const SensorFix* fix);
  void AdvanceCycle(Clock::time_point now);
  std::map<std::string, std::string> Defaults() const;

  EmulatorOptions options_;
  Clock::duration period_;
  FrameReader reader_;
  std::shared_ptr<const LandmarkMap> map_;
  std::map<std::string, std::string> committed_, pending_;
  bool calculating_ = true;  // on from start-up, as after power-on
  Mode mode_ = Mode::kNormal;
  Clock::time_point mode_until_{};   // flash write, height calc: when it ends
  bool resume_calculating_ = false;  // after the flash write
  std::vector<double> heights_cm_;   // height calc samples
  std::vector<int> map_order_;       // map building: IDs to name
  std::size_t map_named_ = 0;
  Clock::time_point next_map_id_{};
  Clock::time_point next_cycle_;
  std::optional<SensorFix> newest_;
  bool fresh_ = false;  // newest_ not reported yet
  std::vector<Outgoing> out_;
  std::vector<std::string> log_;
  EmulatorCounters counters_;
  std::uint64_t commits_ = 0;
};

}  // namespace zenith::stargazer
