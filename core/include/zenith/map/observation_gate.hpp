// The gate before mapping: observations that disagree with a well-established landmark of
// the current map are removed from their frame and reported, never averaged into the map.
// Each frame is located on the map (localize::Localizer, whose outlier test drops a
// landmark whose dots disagree with the others'); a landmark it drops that the map knows
// well (surveyed, or seen in at least `min_observations` frames) is gated. Landmarks the
// map does not know, and frames that see fewer than two known landmarks, pass: they are
// how the map grows. A replayed stream with one landmark moved 30 px cannot drag it.
#pragma once

#include <memory>
#include <vector>

#include "zenith/localize/localizer.hpp"
#include "zenith/map/map_builder.hpp"

namespace zenith::map {

struct GateOptions {
  int min_observations = 10;  // a mapped landmark seen in fewer frames is not yet trusted
  // A landmark is dropped when its dots' RMS residual, after the frame is located, exceeds
  // this: far above a map still being refined (a few tenths of a pixel), far below a
  // tampered or misplaced landmark (tens of pixels). 3 px is 2 cm at 2.5 m and f = 400 px.
  double max_residual_px = 3.0;
};

struct GatedFrame {
  FrameObservation frame;  // without the gated observations
  std::vector<int> gated;  // landmark IDs removed
};

class ObservationGate {
 public:
  // `rigs`: the camera rigs frames refer to (FrameObservation::rig). Throws InputError
  // when the map or a rig is not valid.
  ObservationGate(const LandmarkMap& map, const std::vector<CameraRig>& rigs,
                  GateOptions options = {});
  GatedFrame Apply(const FrameObservation& frame) const;

 private:
  bool Established(int id) const;
  LandmarkMap map_;
  GateOptions options_;
  std::vector<std::unique_ptr<localize::Localizer>> localizers_;  // one per rig
};

}  // namespace zenith::map
