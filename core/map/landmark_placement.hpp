// Where landmarks go before the global optimisation.
//
// LandmarkFromCamera places one landmark from one camera pose (chaining's step).
//
// AverageRelativePoses corrects chaining's drift. Chaining places each landmark from one
// frame, a chain of frames away from the reference, and its error grows along the chain:
// at 1,600 landmarks its dots reproject 36 px RMS off. But every frame that sees two
// landmarks measures their relative pose (yaw difference, offset in the first one's
// axes, height difference) independently of where that frame's camera is: the camera
// pose cancels. Averaged over the frames, these relative poses give the map in two
// linear least-squares solves over the landmark graph (yaws first, then positions given
// the yaws; a 2-D pose graph solved linearly), each a sparse Laplacian system, anchored
// at the landmarks already established (the reference, an existing map). The optimiser
// then starts near its optimum, also along the map's soft modes (the map bending about
// the reference) that it is slow to correct.
#pragma once

#include <Eigen/Geometry>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "zenith/camera_model/camera_model.hpp"
#include "zenith/landmark/landmark_map.hpp"
#include "zenith/map/frame_observation.hpp"
#include "zenith/map/map_builder.hpp"

namespace zenith::map {

// A landmark's pose from a camera pose: its height along the optical axis from its
// apparent size, its position along the ray through its centre, its yaw from its +X axis.
// nullopt without the three corner dots (cells 0, 3, 15).
std::optional<MapLandmark> LandmarkFromCamera(const detect::Detection& d, const LandmarkType& type,
                                              const CameraModel& camera,
                                              const Eigen::Isometry3d& T_world_camera);

struct AveragingSummary {
  int pairs = 0;      // landmark pairs seen together
  int corrected = 0;  // landmarks placed anew (connected to an anchor)
};

// Re-places every landmark of `map` that is not an anchor and is connected to one through
// landmarks seen together, from the averaged relative poses; the others keep their
// chained pose. Each frame is taken through its rig's camera, level (the relative pose of
// two landmarks barely depends on a small tilt).
AveragingSummary AverageRelativePoses(const std::vector<FrameObservation>& frames,
                                      const std::vector<CameraRig>& rigs,
                                      const std::set<int>& anchors, LandmarkMap* map);

}  // namespace zenith::map
