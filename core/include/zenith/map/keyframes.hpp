// Keyframes: the frames worth mapping. A robot at 30 Hz sees the same landmarks from
// nearly the same place for many frames in a row; mapping every one costs the map server
// time and memory and adds almost nothing. A frame is a keyframe of its robot when, against
// that robot's last keyframe,
//   - it sees a landmark the last keyframe did not, or misses one it saw; or
//   - the landmarks in view moved in the image by at least `min_motion_pitches` of their
//     own cell pitch (median over the landmarks both saw): a view from elsewhere, which
//     constrains the landmarks' relative poses anew.
// Image-space only: it needs neither a map nor a pose, so it runs at ingest, before the
// map exists. Resolution-independent through the pitch.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "zenith/map/frame_observation.hpp"

namespace zenith::map {

struct KeyframeOptions {
  double min_motion_pitches = 2.0;  // cell pitches, median over the landmarks seen again

  bool IsValid(std::string* why) const;
};

class KeyframeSelector {
 public:
  explicit KeyframeSelector(KeyframeOptions options = {});

  // Whether `frame` is a keyframe of `robot` (remembered as its last keyframe if so).
  // A frame without landmarks never is.
  bool Accept(const std::string& robot, const FrameObservation& frame);
  // Forgets a robot's last keyframe (its next frame with landmarks is a keyframe).
  void Reset(const std::string& robot);

 private:
  struct Seen {
    int id = 0;
    Eigen::Vector2d center_px;
    double pitch_px = 0;
  };
  KeyframeOptions options_;
  std::map<std::string, std::vector<Seen>> last_;  // by robot, sorted by ID
};

}  // namespace zenith::map
