#include "zenith/map/observation_gate.hpp"

#include <algorithm>
#include <cmath>

namespace zenith::map {

ObservationGate::ObservationGate(const LandmarkMap& map, const std::vector<CameraRig>& rigs,
                                 GateOptions options)
    : map_(map), options_(options) {
  localize::LocalizerOptions located;
  located.outlier_sigma = options.max_residual_px / (located.dot_sigma_px * std::sqrt(2.0));
  for (const auto& rig : rigs)
    localizers_.push_back(
        std::make_unique<localize::Localizer>(map, rig.camera, rig.robot, located));
}

bool ObservationGate::Established(int id) const {
  const MapLandmark* l = map_.Find(id);
  return l && (!l->observations || *l->observations >= options_.min_observations);
}

GatedFrame ObservationGate::Apply(const FrameObservation& frame) const {
  GatedFrame out{frame, {}};
  if (frame.rig >= localizers_.size()) return out;
  const auto known = std::count_if(frame.landmarks.begin(), frame.landmarks.end(),
                                   [&](const detect::Detection& d) { return map_.Find(d.id); });
  if (known < 2) return out;  // nothing to compare with
  const auto pose = localizers_[frame.rig]->Locate(frame.landmarks, frame.time_ns);
  if (!pose) return out;
  for (int id : pose->landmarks_rejected)
    if (Established(id)) out.gated.push_back(id);
  if (out.gated.empty()) return out;
  out.frame.landmarks.erase(std::remove_if(out.frame.landmarks.begin(), out.frame.landmarks.end(),
                                           [&](const detect::Detection& d) {
                                             return std::find(out.gated.begin(), out.gated.end(),
                                                              d.id) != out.gated.end();
                                           }),
                            out.frame.landmarks.end());
  return out;
}

}  // namespace zenith::map
