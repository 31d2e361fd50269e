// Building a landmark map from frames in which landmarks were detected.
//
// 1. The fixed world frame (seed paper 4.1): the reference landmark's frame projected to
//    the floor is the world; the reference is at (0, 0, z) with yaw 0.
// 2. Chaining (seed paper eq. 31), the initial guess: a frame that sees a known landmark
//    gives the camera pose, and the camera pose gives every unknown landmark in the same
//    frame (its height from its apparent size), breadth first from the reference, so that
//    a landmark is a few hops from it rather than a whole drive. Each frame is seen
//    through its own camera rig (intrinsics and mount): robots with different cameras map
//    one ceiling together.
// 3. Global optimisation (Ceres) over every dot of every observation: landmark poses
//    (x, y, z, yaw) and one camera pose per frame used, Huber loss, the reference fixed
//    (the gauge), the robots' bases held near a level floor. Chaining accumulates error
//    along a corridor; the optimum does not.
// 4. Vetting (landmark_vetting.hpp): landmarks that cannot all be real (misread IDs next
//    to the landmark they come from, too few frames, the wrong height) are reported and
//    excluded, and the map is built again without their observations.
// 5. Quality: per-landmark standard deviations from their marginal covariance (the
//    camera poses eliminated, marginal_covariance.hpp: affordable at site scale),
//    observation counts, landmarks seen in one frame only, loop closures (a landmark seen
//    again after a gap).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "zenith/camera_model/camera_model.hpp"
#include "zenith/geometry/robot_config.hpp"
#include "zenith/landmark/landmark_map.hpp"
#include "zenith/map/frame_observation.hpp"
#include "zenith/map/landmark_vetting.hpp"

namespace zenith::map {

// A camera and how it is mounted on its robot: one per robot (or per calibration) in a
// fleet that maps together.
struct CameraRig {
  CameraModel camera;
  RobotConfig robot;
};

// The stages of a build, in order (vetting may build once more without what it excluded).
enum class MapBuildStage { kChaining, kOptimisation, kCovariance, kVetting };
const char* ToString(MapBuildStage stage);  // "chaining", "optimisation", ...

struct MapBuildOptions {
  // The landmark that fixes the world frame; 0 takes the first landmark detected. With an
  // existing map, its reference stays.
  int reference_id = 0;
  bool optimize = true;
  double huber_px = 1.0;  // robust loss scale on dot residuals
  int max_iterations = 50;
  bool estimate_height = true;  // landmark z (the apparent size constrains it)
  // Refine the principal point and k1, k2 together with the map (self-calibration);
  // useful when the calibration is old. The focal length is not observable from a
  // ceiling (it trades against the landmark heights) and stays as calibrated.
  bool refine_intrinsics = false;
  bool compute_covariance = true;
  // The robots drive on a level floor: each frame's robot base is held upright and at
  // floor height (the reference frame's) within these standard deviations (a robot
  // rocking on its suspension, a floor's unevenness). Off for ramps and floors of several
  // levels. With 1 degree and 2 cm, 1,600 landmarks converge in 6 iterations instead of
  // 16 (zenith_map_scale_bench).
  bool level_floor = true;
  double floor_tilt_sigma_rad = 0.0175;
  double floor_height_sigma_m = 0.02;
  // A landmark observed again at least this many frames after it was last seen counts as
  // a loop closure.
  int loop_gap_frames = 100;
  // The IDs installed on the ceiling; detections of other IDs are dropped. Empty: any.
  std::set<int> installed_ids;
  bool vet = true;
  VettingOptions vetting;
  // Called as each stage ends (progress, profiling); may be empty.
  std::function<void(MapBuildStage)> on_stage_end;

  bool IsValid(std::string* why) const;
};

struct MapBuildSummary {
  int frames = 0;
  int frames_used = 0;   // frames with a pose (they saw a mapped landmark)
  int observations = 0;  // landmark detections used
  int landmarks = 0;
  int loop_closures = 0;
  int averaged_pairs = 0;      // landmark pairs seen together, averaged before the optimisation
  int averaged_landmarks = 0;  // landmarks the averaging re-placed (the chained pose dropped)
  std::vector<int> seen_once;  // landmarks observed in a single frame: poorly constrained
  int not_installed = 0;       // detections dropped: ID not in installed_ids
  std::vector<VettingFinding> findings;  // every vetting finding; `excluded` ones left out
  int iterations = 0;
  double initial_rms_px = 0.0;  // dot reprojection RMS of the chained map
  double final_rms_px = 0.0;
  double solve_seconds = 0.0;  // all of BuildMap
  double chaining_seconds = 0.0;
  double optimisation_seconds = 0.0;
  double covariance_seconds = 0.0;
  std::string termination;
  // The optimisation converged (false: it stopped at max_iterations or on a failure, and
  // the map is where it stopped; BriefReport says so).
  bool converged = true;
  std::string covariance_error;  // why no standard deviations were computed (empty: they were)

  std::string BriefReport() const;
};

struct MapBuildResult {
  LandmarkMap chained;                              // the initial guess
  LandmarkMap optimized;                            // equals chained when options.optimize is false
  std::map<int, Eigen::Isometry3d> T_world_camera;  // by frame index, for the frames used
  std::vector<CameraModel> cameras;  // by rig, refined when options.refine_intrinsics
  MapBuildSummary summary;
};

// `rigs`: the camera rigs the frames name. `types`: the landmark types the detections
// refer to. `existing` (optional): a map to extend: its landmarks are the starting point
// and are refined (held near their pose by their standard deviations), new ones are
// added, and each landmark's observation count is the existing one plus the frames'. A
// map served and the frames since it gave it are thus a local update: only what they see
// is solved. Throws InputError when no frame holds the
// reference landmark, a detection's type is unknown or a frame names a rig not given.
MapBuildResult BuildMap(const std::vector<FrameObservation>& frames,
                        const std::vector<CameraRig>& rigs,
                        const std::map<std::string, LandmarkType>& types,
                        const MapBuildOptions& options, const LandmarkMap* existing = nullptr);
// Every frame from one camera rig.
MapBuildResult BuildMap(const std::vector<FrameObservation>& frames, const CameraModel& camera,
                        const RobotConfig& robot, const std::map<std::string, LandmarkType>& types,
                        const MapBuildOptions& options, const LandmarkMap* existing = nullptr);

struct LandmarkDifference {
  int id = 0;
  bool only_in_a = false, only_in_b = false;
  double dx_m = 0, dy_m = 0, dz_m = 0, dyaw_rad = 0;
  double distance_m = 0;  // horizontal
};
// Per-landmark differences b - a, by ID.
std::vector<LandmarkDifference> DiffMaps(const LandmarkMap& a, const LandmarkMap& b);

}  // namespace zenith::map
