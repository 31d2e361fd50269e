#include "zenith/map/keyframes.hpp"

#include <algorithm>

#include "zenith/io/error.hpp"

namespace zenith::map {

bool KeyframeOptions::IsValid(std::string* why) const {
  if (!(min_motion_pitches > 0.0)) {
    if (why) *why = "min_motion_pitches must be > 0";
    return false;
  }
  return true;
}

KeyframeSelector::KeyframeSelector(KeyframeOptions options) : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) throw InputError("keyframe options: " + why);
}

bool KeyframeSelector::Accept(const std::string& robot, const FrameObservation& frame) {
  if (frame.landmarks.empty()) return false;
  std::vector<Seen> seen;
  seen.reserve(frame.landmarks.size());
  for (const auto& d : frame.landmarks) seen.push_back({d.id, d.center_px, d.pitch_px});
  std::sort(seen.begin(), seen.end(), [](const Seen& a, const Seen& b) { return a.id < b.id; });
  auto& last = last_[robot];
  bool key = last.size() != seen.size();
  std::vector<double> motion_pitches;
  for (std::size_t k = 0; k < seen.size() && !key; ++k) {
    if (seen[k].id != last[k].id) {
      key = true;
      break;
    }
    const double pitch_px = std::max(1.0, 0.5 * (seen[k].pitch_px + last[k].pitch_px));
    motion_pitches.push_back((seen[k].center_px - last[k].center_px).norm() / pitch_px);
  }
  if (!key) {
    auto middle = motion_pitches.begin() + motion_pitches.size() / 2;
    std::nth_element(motion_pitches.begin(), middle, motion_pitches.end());
    key = *middle >= options_.min_motion_pitches;
  }
  if (key) last = std::move(seen);
  return key;
}

void KeyframeSelector::Reset(const std::string& robot) { last_.erase(robot); }

}  // namespace zenith::map
