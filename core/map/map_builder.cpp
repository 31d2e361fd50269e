#include "zenith/map/map_builder.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <functional>
#include <set>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "landmark_placement.hpp"
#include "marginal_covariance.hpp"
#include "zenith/camera_model/projection.hpp"
#include "zenith/geometry/pose.hpp"
#include "zenith/io/error.hpp"
#include "zenith/localize/localizer.hpp"

namespace zenith::map {

bool MapBuildOptions::IsValid(std::string* why) const {
  auto fail = [why](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (reference_id != 0 && !IsValidId(reference_id))
    return fail("reference_id is not a valid landmark ID");
  if (!(huber_px > 0.0)) return fail("huber_px must be > 0");
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (loop_gap_frames < 1) return fail("loop_gap_frames must be >= 1");
  if (!(floor_tilt_sigma_rad > 0.0)) return fail("floor_tilt_sigma_rad must be > 0");
  if (!(floor_height_sigma_m > 0.0)) return fail("floor_height_sigma_m must be > 0");
  for (int id : installed_ids)
    if (!IsValidId(id)) return fail("installed_ids holds an ID that is not a valid landmark ID");
  std::string reason;
  if (!vetting.IsValid(&reason)) {
    if (why) *why = "vetting: " + reason;
    return false;
  }
  return true;
}

const char* ToString(MapBuildStage stage) {
  switch (stage) {
    case MapBuildStage::kChaining:
      return "chaining";
    case MapBuildStage::kOptimisation:
      return "optimisation";
    case MapBuildStage::kCovariance:
      return "covariance";
    case MapBuildStage::kVetting:
      return "vetting";
  }
  return "?";
}

std::string MapBuildSummary::BriefReport() const {
  std::ostringstream out;
  out << "map: " << landmarks << " landmarks from " << frames_used << " of " << frames
      << " frames (" << observations << " observations, " << loop_closures << " loop closures, "
      << seen_once.size() << " seen once); ";
  if (averaged_pairs > 0)
    out << averaged_landmarks << " re-placed from the relative poses of " << averaged_pairs
        << " landmark pairs; ";
  out << "dot RMS " << initial_rms_px << " px chained, " << final_rms_px << " px optimised, "
      << iterations << " iterations; " << solve_seconds << " s (chaining " << chaining_seconds
      << ", optimisation " << optimisation_seconds << ", covariance " << covariance_seconds << ")";
  if (!converged)
    out << "; NOT CONVERGED after " << iterations << " iterations (" << termination
        << "): the map is where the optimisation stopped";
  const std::set<int> excluded = ExcludedIds(findings);
  if (!findings.empty())
    out << "; vetting: " << findings.size() << " findings, " << excluded.size()
        << " landmarks left out";
  if (not_installed) out << "; " << not_installed << " detections of IDs not installed dropped";
  return out.str();
}

namespace {

// One dot of one landmark observation. Landmark block: x, y, z, yaw (roll = pitch = 0);
// camera block: T_camera_world as angle-axis and translation.
struct DotResidual {
  DotResidual(const Eigen::Vector2d& cell_L, const Eigen::Vector2d& pixel)
      : cell(cell_L), measured(pixel) {}

  // With the camera's intrinsics and distortion as parameters (refined) ...
  template <typename T>
  bool operator()(const T* landmark, const T* camera, const T* intrinsics, const T* distortion,
                  T* r) const {
    const T c = cos(landmark[3]), s = sin(landmark[3]);
    const T world[3] = {landmark[0] + c * cell.x() - s * cell.y(),
                        landmark[1] + s * cell.x() + c * cell.y(), landmark[2]};
    T p[3];
    ceres::AngleAxisRotatePoint(camera, world, p);
    p[0] += camera[3];
    p[1] += camera[4];
    p[2] += camera[5];
    T pixel[2];
    ProjectToPixel(intrinsics, distortion, p, false, pixel);
    r[0] = pixel[0] - measured.x();
    r[1] = pixel[1] - measured.y();
    return true;
  }

  Eigen::Vector2d cell, measured;
};

// ... or fixed, which is cheaper to differentiate.
struct FixedCameraDotResidual {
  FixedCameraDotResidual(const Eigen::Vector2d& cell_L, const Eigen::Vector2d& pixel,
                         const std::array<double, kIntrinsicCount>& k,
                         const std::array<double, kDistortionCount>& d)
      : dot(cell_L, pixel), intrinsics(k), distortion(d) {}

  template <typename T>
  bool operator()(const T* landmark, const T* camera, T* r) const {
    T k[kIntrinsicCount], d[kDistortionCount];
    for (int i = 0; i < kIntrinsicCount; ++i) k[i] = T(intrinsics[i]);
    for (int i = 0; i < kDistortionCount; ++i) d[i] = T(distortion[i]);
    return dot(landmark, camera, k, d, r);
  }

  DotResidual dot;
  std::array<double, kIntrinsicCount> intrinsics;
  std::array<double, kDistortionCount> distortion;
};

// The previous estimate of a landmark of an existing map, with its standard deviations,
// in the units of a dot residual (a dot's error of kDotSigma_px weighs like one sigma).
constexpr double kDotSigma_px = 0.05;
struct PriorResidual {
  PriorResidual(const MapLandmark& l) : x(l.x_m), y(l.y_m), z(l.z_m), yaw(l.yaw_rad) {
    w_xy = kDotSigma_px / std::max(1e-6, *l.std_xy_m);
    w_yaw = kDotSigma_px / std::max(1e-7, l.std_yaw_rad.value_or(*l.std_xy_m / 0.075));
  }
  template <typename T>
  bool operator()(const T* landmark, T* r) const {
    r[0] = w_xy * (landmark[0] - x);
    r[1] = w_xy * (landmark[1] - y);
    r[2] = w_xy * (landmark[2] - z);
    r[3] = w_yaw * (landmark[3] - yaw);
    return true;
  }
  double x, y, z, yaw, w_xy, w_yaw;
};

// The robot drives on a level floor: its base stays upright and at floor height (z = 0),
// within the given standard deviations, in the units of a dot residual. Camera block as
// for DotResidual; `T_base_camera` the camera's mount.
struct FloorResidual {
  FloorResidual(const Eigen::Isometry3d& T_base_camera, double tilt_sigma_rad,
                double height_sigma_m)
      : w_tilt(kDotSigma_px / tilt_sigma_rad), w_height(kDotSigma_px / height_sigma_m) {
    const Eigen::Matrix3d R_camera_base = T_base_camera.linear().transpose();
    up_camera = R_camera_base.col(2);
    t_camera_base = -(R_camera_base * T_base_camera.translation());
  }
  template <typename T>
  bool operator()(const T* camera, T* r) const {
    const T minus[3] = {-camera[0], -camera[1], -camera[2]};  // R_world_camera
    const T up[3] = {T(up_camera.x()), T(up_camera.y()), T(up_camera.z())};
    T up_world[3];
    ceres::AngleAxisRotatePoint(minus, up, up_world);
    const T p[3] = {T(t_camera_base.x()) - camera[3], T(t_camera_base.y()) - camera[4],
                    T(t_camera_base.z()) - camera[5]};
    T base_world[3];
    ceres::AngleAxisRotatePoint(minus, p, base_world);
    r[0] = w_tilt * up_world[0];
    r[1] = w_tilt * up_world[1];
    r[2] = w_height * base_world[2];
    return true;
  }
  double w_tilt, w_height;
  Eigen::Vector3d up_camera, t_camera_base;
};

// Every frame names a rig that exists and landmark types that are known.
void CheckFrames(const std::vector<FrameObservation>& frames, const std::vector<CameraRig>& rigs,
                 const std::map<std::string, LandmarkType>& types) {
  for (const auto& f : frames) {
    if (f.rig >= rigs.size())
      throw InputError(f.source + ": camera rig " + std::to_string(f.rig) + " (expected below " +
                       std::to_string(rigs.size()) + ")");
    for (const auto& d : f.landmarks) {
      if (!types.count(d.type))
        throw InputError(f.source + ": landmark " + std::to_string(d.id) + " has unknown type '" +
                         d.type + "'");
    }
  }
}

// Step 1: the map to grow. An existing map as it is; otherwise the reference landmark
// alone, which fixes the world frame: at the origin, yaw 0, at its height above the floor
// (the camera pose from that landmark alone).
LandmarkMap StartMap(const std::vector<FrameObservation>& frames,
                     const std::vector<CameraRig>& rigs,
                     const std::map<std::string, LandmarkType>& types,
                     const MapBuildOptions& options, const LandmarkMap* existing) {
  LandmarkMap known;
  known.landmark_types = types;
  if (existing) {
    known = *existing;
    for (const auto& [name, type] : types) known.landmark_types.emplace(name, type);
    if (!known.landmarks.empty() && !known.reference_id)
      known.reference_id = known.landmarks.front().id;
    if (!known.landmarks.empty()) return known;
  }
  for (const auto& f : frames) {
    for (const auto& d : f.landmarks) {
      if (options.reference_id != 0 && d.id != options.reference_id) continue;
      const auto l = LandmarkFromCamera(d, types.at(d.type), rigs[f.rig].camera,
                                        rigs[f.rig].robot.T_base_camera);  // base = world here
      if (!l) continue;
      MapLandmark reference;
      reference.id = d.id;
      reference.type = d.type;
      reference.z_m = l->z_m;
      known.landmarks.push_back(reference);
      known.reference_id = d.id;
      return known;
    }
  }
  throw InputError(options.reference_id ? "no frame shows the reference landmark " +
                                              std::to_string(options.reference_id)
                                        : "no frame shows any landmark");
}

// Step 2: chaining, breadth first from the landmarks mapped (the reference): the frames
// that see a mapped landmark are located on the map as it is, and the landmarks they see
// that are not mapped yet are placed from that pose, then their frames are visited, and
// so on. A landmark is thus placed a few hops from the reference (the covisibility graph's
// depth), not at the end of the robot's whole path before it: chaining's error grows with
// the hops.
void Chain(const std::vector<FrameObservation>& frames, const std::vector<CameraRig>& rigs,
           const std::map<std::string, LandmarkType>& types, LandmarkMap* known) {
  // A localizer per rig over the map as it grows.
  std::vector<std::optional<localize::Localizer>> localizers(rigs.size());
  const auto localizer_of = [&](std::size_t rig) -> localize::Localizer& {
    if (!localizers[rig]) localizers[rig].emplace(*known, rigs[rig].camera, rigs[rig].robot);
    return *localizers[rig];
  };
  std::unordered_map<int, std::vector<std::size_t>> frames_of;  // by landmark ID
  for (std::size_t f = 0; f < frames.size(); ++f)
    for (const auto& d : frames[f].landmarks) frames_of[d.id].push_back(f);
  std::unordered_set<int> mapped;
  std::deque<int> to_visit;
  for (const auto& l : known->landmarks) {
    mapped.insert(l.id);
    to_visit.push_back(l.id);
  }
  std::vector<char> visited(frames.size(), 0);
  while (!to_visit.empty()) {
    const int id = to_visit.front();
    to_visit.pop_front();
    for (const std::size_t f : frames_of[id]) {
      if (visited[f]) continue;
      std::vector<detect::Detection> seen_known;
      for (const auto& d : frames[f].landmarks)
        if (mapped.count(d.id)) seen_known.push_back(d);
      const std::size_t rig = frames[f].rig;
      const auto pose = localizer_of(rig).Locate(seen_known, frames[f].time_ns);
      if (!pose) continue;
      visited[f] = 1;
      for (const auto& d : frames[f].landmarks) {
        if (mapped.count(d.id)) continue;
        if (auto l =
                LandmarkFromCamera(d, types.at(d.type), rigs[rig].camera, pose->T_world_camera)) {
          known->landmarks.push_back(*l);
          for (auto& localizer : localizers)
            if (localizer) localizer->AddLandmark(*l);
          mapped.insert(d.id);
          to_visit.push_back(d.id);
        }
      }
    }
  }
}

// Every frame that sees a mapped landmark located on the map: the optimisation's start.
std::map<int, Eigen::Isometry3d> LocateFrames(const std::vector<FrameObservation>& frames,
                                              const std::vector<CameraRig>& rigs,
                                              const LandmarkMap& known) {
  std::map<int, Eigen::Isometry3d> T_world_camera;
  std::vector<std::optional<localize::Localizer>> localizers(rigs.size());
  const auto localizer_of = [&](std::size_t rig) -> localize::Localizer& {
    if (!localizers[rig]) localizers[rig].emplace(known, rigs[rig].camera, rigs[rig].robot);
    return *localizers[rig];
  };
  std::unordered_set<int> mapped;
  for (const auto& l : known.landmarks) mapped.insert(l.id);
  for (std::size_t f = 0; f < frames.size(); ++f) {
    std::vector<detect::Detection> seen;
    for (const auto& d : frames[f].landmarks) {
      if (mapped.count(d.id)) seen.push_back(d);
    }
    if (seen.empty()) continue;
    if (const auto pose = localizer_of(frames[f].rig).Locate(seen, frames[f].time_ns)) {
      T_world_camera[f] = pose->T_world_camera;
      continue;
    }
    // The landmarks in view disagree on the map (chaining drifts): the pose from one of
    // them is a start the optimisation refines.
    for (const auto& d : seen) {
      if (const auto pose = localizer_of(frames[f].rig).Locate({d}, frames[f].time_ns)) {
        T_world_camera[f] = pose->T_world_camera;
        break;
      }
    }
  }
  return T_world_camera;
}

// Step 3: the global optimisation over every dot of every frame with a pose, as a Ceres
// problem over landmark (x, y, z, yaw), camera and (refined) intrinsics blocks.
class BundleAdjustment {
 public:
  BundleAdjustment(const std::vector<FrameObservation>& frames, const std::vector<CameraRig>& rigs,
                   const LandmarkMap& known, const std::map<int, Eigen::Isometry3d>& T_world_camera,
                   const MapBuildOptions& options)
      : frames_(frames), rigs_(rigs), known_(known), options_(options) {
    for (const auto& l : known.landmarks) landmarks_[l.id] = {l.x_m, l.y_m, l.z_m, l.yaw_rad};
    for (const auto& [f, T] : T_world_camera) cameras_[f] = ToPoseBlock(T.inverse());
    intrinsics_.resize(rigs.size());
    distortion_.resize(rigs.size());
    for (std::size_t r = 0; r < rigs.size(); ++r) {
      const CameraModel& camera = rigs[r].camera;
      intrinsics_[r] = {};
      intrinsics_[r][kFx] = camera.fx_px;
      intrinsics_[r][kFy] = camera.fy_px;
      intrinsics_[r][kCx] = camera.cx_px;
      intrinsics_[r][kCy] = camera.cy_px;
      intrinsics_[r][kSkew] = camera.skew_px;
      distortion_[r] = {};
      if (camera.distortion_model != DistortionModel::kNone)
        std::copy(camera.distortion.begin(), camera.distortion.end(), distortion_[r].begin());
    }
  }

  // A robust residual per dot; counts observations and loop closures.
  void AddDots(MapBuildSummary* summary) {
    for (auto& [f, block] : cameras_) {
      const std::size_t rig = frames_[f].rig;
      for (const auto& d : frames_[f].landmarks) {
        auto it = landmarks_.find(d.id);
        if (it == landmarks_.end()) continue;
        const LandmarkType& type = *known_.FindType(known_.Find(d.id)->type);
        for (const auto& dot : d.dots) {
          const Eigen::Vector2d cell_L = type.CellCenter_L(CellOfBit(dot.cell)).head<2>();
          ceres::LossFunction* loss = new ceres::HuberLoss(options_.huber_px);
          if (options_.refine_intrinsics) {
            dot_blocks_.push_back(problem_.AddResidualBlock(
                new ceres::AutoDiffCostFunction<DotResidual, 2, 4, kPoseBlockSize, kIntrinsicCount,
                                                kDistortionCount>(
                    new DotResidual(cell_L, dot.center_px)),
                loss, it->second.data(), block.data(), intrinsics_[rig].data(),
                distortion_[rig].data()));
          } else {
            dot_blocks_.push_back(problem_.AddResidualBlock(
                new ceres::AutoDiffCostFunction<FixedCameraDotResidual, 2, 4, kPoseBlockSize>(
                    new FixedCameraDotResidual(cell_L, dot.center_px, intrinsics_[rig],
                                               distortion_[rig])),
                loss, it->second.data(), block.data()));
          }
        }
        ++observations_[d.id];
        ++summary->observations;
        frames_of_landmark_[d.id].insert(f);
        if (last_seen_.count(d.id) && f - last_seen_[d.id] >= options_.loop_gap_frames)
          ++summary->loop_closures;
        last_seen_[d.id] = f;
      }
    }
  }

  // Robots drive on a level floor: every frame's base upright and at floor height, within
  // the options' standard deviations. Without it a frame that sees one small landmark
  // trades its camera's tilt against its position almost freely, and the optimisation
  // crawls along those valleys.
  void AddLevelFloor() {
    if (!options_.level_floor) return;
    for (auto& [f, block] : cameras_) {
      problem_.AddResidualBlock(
          new ceres::AutoDiffCostFunction<FloorResidual, 3, kPoseBlockSize>(
              new FloorResidual(rigs_[frames_[f].rig].robot.T_base_camera,
                                options_.floor_tilt_sigma_rad, options_.floor_height_sigma_m)),
          nullptr, block.data());
    }
  }

  // An existing map's landmarks keep what was known of them.
  void AddPriors(const LandmarkMap& existing) {
    for (const auto& l : existing.landmarks) {
      auto it = landmarks_.find(l.id);
      if (!l.std_xy_m || it == landmarks_.end() || !problem_.HasParameterBlock(it->second.data()))
        continue;
      problem_.AddResidualBlock(
          new ceres::AutoDiffCostFunction<PriorResidual, 4, 4>(new PriorResidual(l)), nullptr,
          it->second.data());
    }
  }

  // What stays fixed: the reference landmark (the gauge), the heights unless estimated,
  // and of refined cameras all but the principal point, k1 and k2.
  void FixUnobservable() {
    for (std::size_t r = 0; r < rigs_.size(); ++r) {
      if (!options_.refine_intrinsics || !problem_.HasParameterBlock(intrinsics_[r].data()))
        continue;
      // The focal length stays: seen from below a ceiling, a longer focal length and
      // higher landmarks give the same images (the ambiguity of a fronto-parallel plane),
      // so the map cannot fix it; skew and higher terms stay too.
      problem_.SetManifold(intrinsics_[r].data(),
                           new ceres::SubsetManifold(kIntrinsicCount, {kFx, kFy, kSkew}));
      problem_.SetManifold(distortion_[r].data(),
                           new ceres::SubsetManifold(kDistortionCount, {2, 3, 4, 5, 6, 7}));
    }
    reference_ = *known_.reference_id;
    if (problem_.HasParameterBlock(landmarks_[reference_].data()))
      problem_.SetParameterBlockConstant(landmarks_[reference_].data());
    if (!options_.estimate_height) {
      for (auto& [id, block] : landmarks_) {
        if (id != reference_ && problem_.HasParameterBlock(block.data()))
          problem_.SetManifold(block.data(), new ceres::SubsetManifold(4, {2}));
      }
    }
  }

  // The dots' reprojection RMS (the priors left out), in pixels.
  double DotRms_px() {
    const int dots = static_cast<int>(dot_blocks_.size());
    double cost = 0.0;
    ceres::Problem::EvaluateOptions evaluate;
    evaluate.apply_loss_function = false;
    evaluate.residual_blocks = dot_blocks_;
    problem_.Evaluate(evaluate, &cost, nullptr, nullptr, nullptr);
    return dots ? std::sqrt(2.0 * cost / dots) : 0.0;
  }
  bool Empty() const { return dot_blocks_.empty(); }

  // Levenberg-Marquardt with the camera poses eliminated first (Schur).
  void Solve(MapBuildSummary* summary) {
    ceres::Solver::Options solver;
    // The landmarks' reduced system is as sparse as their covisibility: dense only for a
    // Ceres built without a sparse library.
    solver.linear_solver_type =
        ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE) ||
                ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::EIGEN_SPARSE)
            ? ceres::SPARSE_SCHUR
            : ceres::DENSE_SCHUR;
    // Start close to Gauss-Newton. A large map's soft modes (the whole map turning about
    // the reference, a corridor bending) have tiny eigenvalues; Ceres' default damping
    // (radius 1e4) outweighs them and Levenberg-Marquardt crawls: at 400 landmarks it
    // stopped after 50 iterations 0.5 m off. Bad steps far from the optimum shrink the
    // radius within a few iterations.
    solver.initial_trust_region_radius = 1e12;
    solver.max_num_iterations = options_.max_iterations;
    solver.num_threads = 1;
    // Stop when an iteration gains under 1 % of a unit of chi-square. Ceres compares the
    // gain with the cost, which at the optimum is about residuals / 2 units of the residual
    // variance: its default, 1e-6 of the cost, is 0.6 units at 1,600 landmarks. There a turn
    // of the whole map about the reference, a soft mode, gains less than that an iteration
    // while still far off: one noise draw stopped after 14 iterations 0.42 mrad (about two
    // standard deviations) from the optimum it reached after 30.
    solver.function_tolerance = std::min(1e-6, 0.02 / std::max(1, problem_.NumResiduals()));
    auto* ordering = new ceres::ParameterBlockOrdering;
    for (auto& [f, block] : cameras_) ordering->AddElementToGroup(block.data(), 0);
    for (auto& [id, block] : landmarks_) {
      if (problem_.HasParameterBlock(block.data())) ordering->AddElementToGroup(block.data(), 1);
    }
    for (std::size_t r = 0; r < rigs_.size(); ++r) {
      if (!options_.refine_intrinsics || !problem_.HasParameterBlock(intrinsics_[r].data()))
        continue;
      ordering->AddElementToGroup(intrinsics_[r].data(), 1);
      ordering->AddElementToGroup(distortion_[r].data(), 1);
    }
    solver.linear_solver_ordering.reset(ordering);
    ceres::Solve(solver, &problem_, &solved_);
    summary->optimisation_seconds = solved_.total_time_in_seconds;
    summary->iterations = static_cast<int>(solved_.iterations.size());
    summary->termination = solved_.message;
    summary->converged = solved_.termination_type == ceres::CONVERGENCE;
  }

  // Each landmark's position (x and y together) and yaw standard deviations, scaled by
  // the residual variance per axis (Ceres assumes unit variance). Empty when Ceres cannot
  // compute them.
  std::map<int, std::pair<double, double>> LandmarkStd(MapBuildSummary* summary) {
    std::vector<const double*> cameras, landmarks;
    std::vector<int> ids;
    for (auto& [f, block] : cameras_) cameras.push_back(block.data());
    for (auto& [id, block] : landmarks_) {
      if (id == reference_ || !problem_.HasParameterBlock(block.data())) continue;
      landmarks.push_back(block.data());
      ids.push_back(id);
    }
    const auto start = std::chrono::steady_clock::now();
    std::vector<Eigen::MatrixXd> covariances;
    std::string why;
    const bool computed = MarginalCovariances(problem_, cameras, landmarks, &covariances, &why);
    summary->covariance_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::map<int, std::pair<double, double>> std_xy_yaw;
    if (!computed) {
      summary->covariance_error = why;
      return std_xy_yaw;
    }
    // The residual variance, unbiased: the cost over the residuals less the parameters
    // fitted to them (the priors' residuals are in units of a dot's noise too). Over the
    // residuals alone it came out 4-6 % low in std (100 and 400 landmarks): each camera's six
    // parameters absorb part of its dots' noise.
    std::vector<double*> blocks;
    problem_.GetParameterBlocks(&blocks);
    int fitted = 0;
    for (double* block : blocks)
      if (!problem_.IsParameterBlockConstant(block))
        fitted += problem_.ParameterBlockTangentSize(block);
    const double sigma2 =
        std::max(1e-12, 2.0 * solved_.final_cost / std::max(1, problem_.NumResiduals() - fitted));
    for (std::size_t i = 0; i < ids.size(); ++i) {
      // Tangent (x, y, z, yaw), or (x, y, yaw) when the height is held.
      const Eigen::MatrixXd& c = covariances[i];
      const int yaw = static_cast<int>(c.rows()) - 1;
      std_xy_yaw[ids[i]] = {std::sqrt(std::max(0.0, (c(0, 0) + c(1, 1)) * sigma2)),
                            std::sqrt(std::max(0.0, c(yaw, yaw) * sigma2))};
    }
    return std_xy_yaw;
  }

  // Step 4: the optimised map (with each landmark's count and quality), camera poses and
  // cameras into the result.
  void Report(const std::map<int, Eigen::Isometry3d>& T_world_camera,
              const std::map<int, std::pair<double, double>>& std_xy_yaw, MapBuildResult* result) {
    result->optimized = known_;
    for (auto& l : result->optimized.landmarks) {
      const auto& b = landmarks_[l.id];
      if (options_.optimize) {
        l.x_m = b[0], l.y_m = b[1], l.z_m = b[2], l.yaw_rad = WrapAngle(b[3]);
      }
      // An existing map's count, plus this build's frames.
      l.observations =
          l.observations.value_or(0) + (observations_.count(l.id) ? observations_[l.id] : 0);
      if (const auto it = std_xy_yaw.find(l.id); it != std_xy_yaw.end()) {
        l.std_xy_m = it->second.first;
        l.std_yaw_rad = it->second.second;
      }
      if (frames_of_landmark_[l.id].size() == 1) result->summary.seen_once.push_back(l.id);
    }
    for (const auto& [f, block] : cameras_) {
      result->T_world_camera[f] =
          options_.optimize ? FromPoseBlock(block).inverse() : T_world_camera.at(f);
    }
    for (std::size_t r = 0; r < rigs_.size(); ++r) {
      CameraModel camera = rigs_[r].camera;
      if (options_.refine_intrinsics) {
        camera.fx_px = intrinsics_[r][kFx];
        camera.fy_px = intrinsics_[r][kFy];
        camera.cx_px = intrinsics_[r][kCx];
        camera.cy_px = intrinsics_[r][kCy];
        std::copy(distortion_[r].begin(), distortion_[r].end(), camera.distortion.begin());
      }
      result->cameras.push_back(camera);
    }
    result->summary.frames_used = static_cast<int>(cameras_.size());
  }

 private:
  const std::vector<FrameObservation>& frames_;
  const std::vector<CameraRig>& rigs_;
  const LandmarkMap& known_;
  const MapBuildOptions& options_;
  std::map<int, std::array<double, 4>> landmarks_;
  std::map<int, std::array<double, kPoseBlockSize>> cameras_;
  std::vector<std::array<double, kIntrinsicCount>> intrinsics_;
  std::vector<std::array<double, kDistortionCount>> distortion_;
  ceres::Problem problem_;
  std::vector<ceres::ResidualBlockId> dot_blocks_;
  ceres::Solver::Summary solved_;
  int reference_ = 0;
  std::map<int, int> observations_, last_seen_;
  std::map<int, std::set<int>> frames_of_landmark_;
};

// Steps 1-4 over the frames as given.
MapBuildResult BuildOnce(const std::vector<FrameObservation>& frames,
                         const std::vector<CameraRig>& rigs,
                         const std::map<std::string, LandmarkType>& types,
                         const MapBuildOptions& options, const LandmarkMap* existing) {
  CheckFrames(frames, rigs, types);
  const auto start = std::chrono::steady_clock::now();
  MapBuildResult result;
  LandmarkMap known = StartMap(frames, rigs, types, options, existing);
  Chain(frames, rigs, types, &known);
  if (options.optimize) {
    std::set<int> anchors;
    for (const auto& l : known.landmarks)
      if (existing ? existing->Find(l.id) != nullptr : l.id == *known.reference_id)
        anchors.insert(l.id);
    const AveragingSummary averaging = AverageRelativePoses(frames, rigs, anchors, &known);
    result.summary.averaged_pairs = averaging.pairs;
    result.summary.averaged_landmarks = averaging.corrected;
  }
  const std::map<int, Eigen::Isometry3d> T_world_camera = LocateFrames(frames, rigs, known);
  result.chained = known;

  BundleAdjustment bundle(frames, rigs, known, T_world_camera, options);
  bundle.AddDots(&result.summary);
  if (existing) bundle.AddPriors(*existing);
  bundle.AddLevelFloor();
  bundle.FixUnobservable();
  result.summary.initial_rms_px = bundle.DotRms_px();
  result.summary.chaining_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const auto stage_end = [&](MapBuildStage stage) {
    if (options.on_stage_end) options.on_stage_end(stage);
  };
  stage_end(MapBuildStage::kChaining);
  std::map<int, std::pair<double, double>> std_xy_yaw;
  if (options.optimize && !bundle.Empty()) {
    bundle.Solve(&result.summary);
    stage_end(MapBuildStage::kOptimisation);
    if (options.compute_covariance) {
      std_xy_yaw = bundle.LandmarkStd(&result.summary);
      stage_end(MapBuildStage::kCovariance);
    }
  }
  result.summary.final_rms_px = bundle.DotRms_px();
  bundle.Report(T_world_camera, std_xy_yaw, &result);
  result.summary.frames = static_cast<int>(frames.size());
  result.summary.landmarks = static_cast<int>(result.optimized.landmarks.size());
  result.summary.solve_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

// The frames without the detections of the given IDs.
std::vector<FrameObservation> Without(const std::vector<FrameObservation>& frames,
                                      const std::function<bool(int)>& drop, int* dropped) {
  std::vector<FrameObservation> out = frames;
  for (auto& f : out) {
    const auto end = std::remove_if(f.landmarks.begin(), f.landmarks.end(),
                                    [&](const detect::Detection& d) { return drop(d.id); });
    if (dropped) *dropped += static_cast<int>(f.landmarks.end() - end);
    f.landmarks.erase(end, f.landmarks.end());
  }
  return out;
}

}  // namespace

MapBuildResult BuildMap(const std::vector<FrameObservation>& frames, const CameraModel& camera,
                        const RobotConfig& robot, const std::map<std::string, LandmarkType>& types,
                        const MapBuildOptions& options, const LandmarkMap* existing) {
  return BuildMap(frames, std::vector<CameraRig>{{camera, robot}}, types, options, existing);
}

MapBuildResult BuildMap(const std::vector<FrameObservation>& frames,
                        const std::vector<CameraRig>& rigs,
                        const std::map<std::string, LandmarkType>& types,
                        const MapBuildOptions& options, const LandmarkMap* existing) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("map build options: " + why);
  const auto start = std::chrono::steady_clock::now();
  int not_installed = 0;
  const std::vector<FrameObservation> installed =
      options.installed_ids.empty()
          ? frames
          : Without(
                frames, [&](int id) { return !options.installed_ids.count(id); }, &not_installed);
  MapBuildResult result = BuildOnce(installed, rigs, types, options, existing);
  if (options.vet) {
    std::set<int> established;
    if (result.optimized.reference_id) established.insert(*result.optimized.reference_id);
    if (existing)
      for (const auto& l : existing->landmarks) established.insert(l.id);
    const std::vector<VettingFinding> findings =
        VetLandmarks(result.optimized, established, options.vetting);
    const std::set<int> excluded = ExcludedIds(findings);
    if (!excluded.empty()) {
      result = BuildOnce(Without(
                             installed, [&](int id) { return excluded.count(id) > 0; }, nullptr),
                         rigs, types, options, existing);
    }
    result.summary.findings = findings;
    if (options.on_stage_end) options.on_stage_end(MapBuildStage::kVetting);
  }
  result.summary.not_installed = not_installed;
  result.summary.solve_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

std::vector<LandmarkDifference> DiffMaps(const LandmarkMap& a, const LandmarkMap& b) {
  std::vector<LandmarkDifference> out;
  for (const auto& la : a.landmarks) {
    LandmarkDifference d;
    d.id = la.id;
    if (const MapLandmark* lb = b.Find(la.id)) {
      d.dx_m = lb->x_m - la.x_m;
      d.dy_m = lb->y_m - la.y_m;
      d.dz_m = lb->z_m - la.z_m;
      d.dyaw_rad = WrapAngle(lb->yaw_rad - la.yaw_rad);
      d.distance_m = std::hypot(d.dx_m, d.dy_m);
    } else {
      d.only_in_a = true;
    }
    out.push_back(d);
  }
  for (const auto& lb : b.landmarks) {
    if (!a.Find(lb.id)) {
      LandmarkDifference d;
      d.id = lb.id;
      d.only_in_b = true;
      out.push_back(d);
    }
  }
  return out;
}

}  // namespace zenith::map
