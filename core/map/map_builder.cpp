#include "zenith/map/map_builder.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <set>
#include <sstream>

#include "zenith/calib/reprojection_residual.hpp"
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
  for (int id : installed_ids)
    if (!IsValidId(id)) return fail("installed_ids holds an ID that is not a valid landmark ID");
  std::string reason;
  if (!vetting.IsValid(&reason)) {
    if (why) *why = "vetting: " + reason;
    return false;
  }
  return true;
}

std::string MapBuildSummary::BriefReport() const {
  std::ostringstream out;
  out << "map: " << landmarks << " landmarks from " << frames_used << " of " << frames
      << " frames (" << observations << " observations, " << loop_closures << " loop closures, "
      << seen_once.size() << " seen once); dot RMS " << initial_rms_px << " px chained, "
      << final_rms_px << " px optimised, " << iterations << " iterations; " << solve_seconds
      << " s (chaining " << chaining_seconds << ", optimisation " << optimisation_seconds
      << ", covariance " << covariance_seconds << ")";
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
    calib::ProjectToPixel(intrinsics, distortion, p, false, pixel);
    r[0] = pixel[0] - measured.x();
    r[1] = pixel[1] - measured.y();
    return true;
  }

  Eigen::Vector2d cell, measured;
};

// ... or fixed, which is cheaper to differentiate.
struct FixedCameraDotResidual {
  FixedCameraDotResidual(const Eigen::Vector2d& cell_L, const Eigen::Vector2d& pixel,
                         const std::array<double, calib::kIntrinsicCount>& k,
                         const std::array<double, calib::kDistortionCount>& d)
      : dot(cell_L, pixel), intrinsics(k), distortion(d) {}

  template <typename T>
  bool operator()(const T* landmark, const T* camera, T* r) const {
    T k[calib::kIntrinsicCount], d[calib::kDistortionCount];
    for (int i = 0; i < calib::kIntrinsicCount; ++i) k[i] = T(intrinsics[i]);
    for (int i = 0; i < calib::kDistortionCount; ++i) d[i] = T(distortion[i]);
    return dot(landmark, camera, k, d, r);
  }

  DotResidual dot;
  std::array<double, calib::kIntrinsicCount> intrinsics;
  std::array<double, calib::kDistortionCount> distortion;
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

std::array<double, 6> ToBlock(const Eigen::Isometry3d& T_camera_world) {
  const Eigen::AngleAxisd aa(T_camera_world.linear());
  const Eigen::Vector3d r = aa.angle() * aa.axis(), t = T_camera_world.translation();
  return {r.x(), r.y(), r.z(), t.x(), t.y(), t.z()};
}

Eigen::Isometry3d FromBlock(const std::array<double, 6>& b) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d r(b[0], b[1], b[2]);
  if (r.norm() > 0) T.linear() = Eigen::AngleAxisd(r.norm(), r / r.norm()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(b[3], b[4], b[5]);
  return T;
}

// A new landmark's pose from the camera pose: its height along the optical axis from its
// apparent size, its position along the ray through its centre, its yaw from its +X axis.
std::optional<MapLandmark> LandmarkFromCamera(const detect::Detection& d, const LandmarkType& type,
                                              const CameraModel& camera,
                                              const Eigen::Isometry3d& T_world_camera) {
  const Eigen::Vector2d* corners[3] = {nullptr, nullptr, nullptr};
  for (const auto& dot : d.dots) {
    if (dot.cell == 0) corners[0] = &dot.center_px;
    if (dot.cell == 3) corners[1] = &dot.center_px;
    if (dot.cell == 15) corners[2] = &dot.center_px;
  }
  if (!corners[0] || !corners[1] || !corners[2]) return std::nullopt;
  const Eigen::Vector2d a = camera.Undistort(*corners[0]), b = camera.Undistort(*corners[1]),
                        c = camera.Undistort(*corners[2]);
  const double legs = 0.5 * ((b - a).norm() + (c - b).norm());  // 3 pitches over the distance
  if (!(legs > 0)) return std::nullopt;
  const double depth_m = 3 * type.pitch_m / legs;
  const Eigen::Vector2d n = camera.Undistort(d.center_px);
  const Eigen::Vector3d centre_world =
      T_world_camera * (depth_m * Eigen::Vector3d(n.x(), n.y(), 1.0));
  const Eigen::Vector3d x_axis_world =
      T_world_camera.linear() * Eigen::Vector3d((b - a).x(), (b - a).y(), 0.0);
  MapLandmark l;
  l.id = d.id;
  l.type = d.type;
  l.x_m = centre_world.x();
  l.y_m = centre_world.y();
  l.z_m = centre_world.z();
  l.yaw_rad = std::atan2(x_axis_world.y(), x_axis_world.x());
  return l;
}

// Steps 1-3 and 5 over the frames as given.
MapBuildResult BuildOnce(const std::vector<FrameObservation>& frames,
                         const std::vector<CameraRig>& rigs,
                         const std::map<std::string, LandmarkType>& types,
                         const MapBuildOptions& options, const LandmarkMap* existing) {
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
  const auto start = std::chrono::steady_clock::now();
  LandmarkMap known;
  known.landmark_types = types;
  if (existing) {
    known = *existing;
    for (const auto& [name, type] : types) known.landmark_types.emplace(name, type);
  }

  // 1. The reference landmark fixes the world frame.
  if (known.landmarks.empty()) {
    for (const auto& f : frames) {
      for (const auto& d : f.landmarks) {
        if (options.reference_id != 0 && d.id != options.reference_id) continue;
        // In its own frame: camera pose from the landmark alone, then the landmark at the
        // origin with yaw 0 and its height above the floor.
        const LandmarkType& type = types.at(d.type);
        const auto l = LandmarkFromCamera(d, type, rigs[f.rig].camera,
                                          rigs[f.rig].robot.T_base_camera);  // base = world here
        if (!l) continue;
        MapLandmark reference;
        reference.id = d.id;
        reference.type = d.type;
        reference.z_m = l->z_m;
        known.landmarks.push_back(reference);
        known.reference_id = d.id;
        break;
      }
      if (!known.landmarks.empty()) break;
    }
    if (known.landmarks.empty()) {
      throw InputError(options.reference_id ? "no frame shows the reference landmark " +
                                                  std::to_string(options.reference_id)
                                            : "no frame shows any landmark");
    }
  } else if (!known.reference_id) {
    known.reference_id = known.landmarks.front().id;
  }

  // 2. Chaining, pass after pass, until no frame adds a landmark.
  MapBuildResult result;
  std::map<int, Eigen::Isometry3d> T_world_camera;
  // A localizer per rig over the map as it is; rebuilt only when the map grew.
  std::vector<std::optional<localize::Localizer>> localizers(rigs.size());
  std::vector<std::size_t> localizer_sizes(rigs.size(), 0);
  const auto localizer_of = [&](std::size_t rig) -> localize::Localizer& {
    if (!localizers[rig] || localizer_sizes[rig] != known.landmarks.size()) {
      localizers[rig].emplace(known, rigs[rig].camera, rigs[rig].robot);
      localizer_sizes[rig] = known.landmarks.size();
    }
    return *localizers[rig];
  };
  bool added = true;
  while (added) {
    added = false;
    for (std::size_t f = 0; f < frames.size(); ++f) {
      std::vector<detect::Detection> seen_known;
      bool has_unknown = false;
      for (const auto& d : frames[f].landmarks) {
        if (known.Find(d.id))
          seen_known.push_back(d);
        else
          has_unknown = true;
      }
      if (seen_known.empty() || (T_world_camera.count(f) && !has_unknown)) continue;
      const std::size_t rig = frames[f].rig;
      const auto pose = localizer_of(rig).Locate(seen_known, frames[f].time_ns);
      if (!pose) continue;
      T_world_camera[f] = pose->T_world_camera;
      for (const auto& d : frames[f].landmarks) {
        if (known.Find(d.id)) continue;
        if (auto l =
                LandmarkFromCamera(d, types.at(d.type), rigs[rig].camera, pose->T_world_camera)) {
          known.landmarks.push_back(*l);
          added = true;
        }
      }
    }
  }
  // Camera poses for the frames seen before all their landmarks were mapped.
  for (std::size_t f = 0; f < frames.size(); ++f) {
    std::vector<detect::Detection> seen;
    for (const auto& d : frames[f].landmarks) {
      if (known.Find(d.id)) seen.push_back(d);
    }
    if (seen.empty()) continue;
    if (const auto pose = localizer_of(frames[f].rig).Locate(seen, frames[f].time_ns))
      T_world_camera[f] = pose->T_world_camera;
  }
  result.chained = known;

  // 3. Global optimisation over every dot.
  std::map<int, std::array<double, 4>> landmark_blocks;
  for (const auto& l : known.landmarks) landmark_blocks[l.id] = {l.x_m, l.y_m, l.z_m, l.yaw_rad};
  std::map<int, std::array<double, 6>> camera_blocks;
  for (const auto& [f, T] : T_world_camera) camera_blocks[f] = ToBlock(T.inverse());
  // Intrinsics and distortion per rig (parameter blocks when refined).
  std::vector<std::array<double, calib::kIntrinsicCount>> intrinsics(rigs.size());
  std::vector<std::array<double, calib::kDistortionCount>> distortion(rigs.size());
  for (std::size_t r = 0; r < rigs.size(); ++r) {
    const CameraModel& camera = rigs[r].camera;
    intrinsics[r] = {};
    intrinsics[r][calib::kFx] = camera.fx_px;
    intrinsics[r][calib::kFy] = camera.fy_px;
    intrinsics[r][calib::kCx] = camera.cx_px;
    intrinsics[r][calib::kCy] = camera.cy_px;
    intrinsics[r][calib::kSkew] = camera.skew_px;
    distortion[r] = {};
    if (camera.distortion_model != DistortionModel::kNone)
      std::copy(camera.distortion.begin(), camera.distortion.end(), distortion[r].begin());
  }
  ceres::Problem problem;
  std::map<int, int> observations;
  std::map<int, int> last_seen;
  std::map<int, std::set<int>> frames_of_landmark;
  int dots = 0;
  std::vector<ceres::ResidualBlockId> dot_blocks;
  for (auto& [f, block] : camera_blocks) {
    const std::size_t rig = frames[f].rig;
    for (const auto& d : frames[f].landmarks) {
      auto it = landmark_blocks.find(d.id);
      if (it == landmark_blocks.end()) continue;
      const LandmarkType& type = *known.FindType(known.Find(d.id)->type);
      for (const auto& dot : d.dots) {
        const Eigen::Vector2d cell_L = type.CellCenter_L(CellOfBit(dot.cell)).head<2>();
        ceres::LossFunction* loss = new ceres::HuberLoss(options.huber_px);
        if (options.refine_intrinsics) {
          dot_blocks.push_back(problem.AddResidualBlock(
              new ceres::AutoDiffCostFunction<DotResidual, 2, 4, 6, calib::kIntrinsicCount,
                                              calib::kDistortionCount>(
                  new DotResidual(cell_L, dot.center_px)),
              loss, it->second.data(), block.data(), intrinsics[rig].data(),
              distortion[rig].data()));
        } else {
          dot_blocks.push_back(problem.AddResidualBlock(
              new ceres::AutoDiffCostFunction<FixedCameraDotResidual, 2, 4, 6>(
                  new FixedCameraDotResidual(cell_L, dot.center_px, intrinsics[rig],
                                             distortion[rig])),
              loss, it->second.data(), block.data()));
        }
        ++dots;
      }
      ++observations[d.id];
      ++result.summary.observations;
      frames_of_landmark[d.id].insert(f);
      if (last_seen.count(d.id) && f - last_seen[d.id] >= options.loop_gap_frames)
        ++result.summary.loop_closures;
      last_seen[d.id] = f;
    }
  }
  // An existing map's landmarks keep what was known of them.
  if (existing) {
    for (const auto& l : existing->landmarks) {
      auto it = landmark_blocks.find(l.id);
      if (!l.std_xy_m || it == landmark_blocks.end() ||
          !problem.HasParameterBlock(it->second.data()))
        continue;
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<PriorResidual, 4, 4>(new PriorResidual(l)), nullptr,
          it->second.data());
    }
  }
  for (std::size_t r = 0; r < rigs.size(); ++r) {
    if (!options.refine_intrinsics || !problem.HasParameterBlock(intrinsics[r].data())) continue;
    // Principal point, k1 and k2. The focal length stays: seen from below a ceiling, a
    // longer focal length and higher landmarks give the same images (the ambiguity of a
    // fronto-parallel plane), so the map cannot fix it; skew and higher terms stay too.
    problem.SetManifold(
        intrinsics[r].data(),
        new ceres::SubsetManifold(calib::kIntrinsicCount, {calib::kFx, calib::kFy, calib::kSkew}));
    problem.SetManifold(distortion[r].data(),
                        new ceres::SubsetManifold(calib::kDistortionCount, {2, 3, 4, 5, 6, 7}));
  }
  const int reference = *known.reference_id;
  if (problem.HasParameterBlock(landmark_blocks[reference].data())) {
    problem.SetParameterBlockConstant(landmark_blocks[reference].data());
  }
  if (!options.estimate_height) {
    for (auto& [id, block] : landmark_blocks) {
      if (id != reference && problem.HasParameterBlock(block.data())) {
        problem.SetManifold(block.data(), new ceres::SubsetManifold(4, {2}));
      }
    }
  }
  const auto rms = [&] {
    double cost = 0.0;
    ceres::Problem::EvaluateOptions evaluate;
    evaluate.apply_loss_function = false;
    evaluate.residual_blocks = dot_blocks;  // the dots only, not the priors
    problem.Evaluate(evaluate, &cost, nullptr, nullptr, nullptr);
    return dots ? std::sqrt(2.0 * cost / dots) : 0.0;
  };
  result.summary.initial_rms_px = rms();
  const double chain_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::map<int, std::pair<double, double>> std_xy_yaw;
  if (options.optimize && dots > 0) {
    ceres::Solver::Options solver;
    solver.linear_solver_type = ceres::DENSE_SCHUR;
    solver.max_num_iterations = options.max_iterations;
    solver.num_threads = 1;
    auto* ordering = new ceres::ParameterBlockOrdering;
    for (auto& [f, block] : camera_blocks) ordering->AddElementToGroup(block.data(), 0);
    for (auto& [id, block] : landmark_blocks) {
      if (problem.HasParameterBlock(block.data())) ordering->AddElementToGroup(block.data(), 1);
    }
    for (std::size_t r = 0; r < rigs.size(); ++r) {
      if (!options.refine_intrinsics || !problem.HasParameterBlock(intrinsics[r].data())) continue;
      ordering->AddElementToGroup(intrinsics[r].data(), 1);
      ordering->AddElementToGroup(distortion[r].data(), 1);
    }
    solver.linear_solver_ordering.reset(ordering);
    ceres::Solver::Summary summary;
    ceres::Solve(solver, &problem, &summary);
    result.summary.optimisation_seconds = summary.total_time_in_seconds;
    result.summary.iterations = static_cast<int>(summary.iterations.size());
    result.summary.termination = summary.message;
    if (options.compute_covariance) {
      ceres::Covariance::Options cov_options;
      cov_options.algorithm_type = ceres::SPARSE_QR;
      ceres::Covariance covariance(cov_options);
      std::vector<std::pair<const double*, const double*>> blocks;
      for (auto& [id, block] : landmark_blocks) {
        if (id != reference && problem.HasParameterBlock(block.data()))
          blocks.emplace_back(block.data(), block.data());
      }
      const auto covariance_start = std::chrono::steady_clock::now();
      const bool computed = covariance.Compute(blocks, &problem);
      result.summary.covariance_seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - covariance_start)
              .count();
      if (computed) {
        // Scale by the residual variance per axis (Ceres assumes unit variance).
        const double sigma2 = std::max(1e-12, 2.0 * summary.final_cost / std::max(1, 2 * dots));
        for (auto& [id, block] : landmark_blocks) {
          if (id == reference || !problem.HasParameterBlock(block.data())) continue;
          double c[16];
          covariance.GetCovarianceBlock(block.data(), block.data(), c);
          std_xy_yaw[id] = {std::sqrt(std::max(0.0, (c[0] + c[5]) * sigma2)),
                            std::sqrt(std::max(0.0, c[15] * sigma2))};
        }
      }
    }
  }
  result.summary.final_rms_px = rms();

  // 4. The maps and the quality report.
  result.optimized = known;
  for (auto& l : result.optimized.landmarks) {
    const auto& b = landmark_blocks[l.id];
    if (options.optimize) {
      l.x_m = b[0], l.y_m = b[1], l.z_m = b[2], l.yaw_rad = WrapAngle(b[3]);
    }
    l.observations = observations.count(l.id) ? observations[l.id] : 0;
    if (std_xy_yaw.count(l.id)) {
      l.std_xy_m = std_xy_yaw[l.id].first;
      l.std_yaw_rad = std_xy_yaw[l.id].second;
    }
    if (frames_of_landmark[l.id].size() == 1) result.summary.seen_once.push_back(l.id);
  }
  for (const auto& [f, block] : camera_blocks) {
    result.T_world_camera[f] = options.optimize ? FromBlock(block).inverse() : T_world_camera[f];
  }
  for (std::size_t r = 0; r < rigs.size(); ++r) {
    CameraModel camera = rigs[r].camera;
    if (options.refine_intrinsics) {
      camera.fx_px = intrinsics[r][calib::kFx];
      camera.fy_px = intrinsics[r][calib::kFy];
      camera.cx_px = intrinsics[r][calib::kCx];
      camera.cy_px = intrinsics[r][calib::kCy];
      std::copy(distortion[r].begin(), distortion[r].end(), camera.distortion.begin());
    }
    result.cameras.push_back(camera);
  }
  result.summary.frames = static_cast<int>(frames.size());
  result.summary.frames_used = static_cast<int>(camera_blocks.size());
  result.summary.landmarks = static_cast<int>(result.optimized.landmarks.size());
  result.summary.solve_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.summary.chaining_seconds = chain_s;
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
