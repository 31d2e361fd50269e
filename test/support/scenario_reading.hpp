// A named scenario read as a user sets Zenith up for it: the detector with the scenario's
// map (and its calibration, unless asked not to), the localizer with its map, camera and
// mount. For the scenario tests and benchmarks.
#pragma once

#include "zenith/detect/detector.hpp"
#include "zenith/localize/localizer.hpp"
#include "zenith/sim/scenario.hpp"

namespace zenith::test {

inline detect::Detector ScenarioDetector(const sim::Scenario& scenario, bool calibrated = true) {
  detect::Detector detector;
  detector.SetMap(scenario.scene.map);
  if (calibrated) detector.SetCamera(scenario.camera);
  return detector;
}

inline localize::Localizer ScenarioLocalizer(const sim::Scenario& scenario) {
  return localize::Localizer(scenario.scene.map, scenario.camera, scenario.robot);
}

}  // namespace zenith::test
