#include "zenith/localize/localizer.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "zenith/geometry/pose.hpp"
#include "zenith/io/error.hpp"

namespace zenith::localize {

bool LocalizerOptions::IsValid(std::string* why) const {
  auto fail = [why](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (!(dot_sigma_px > 0.0)) return fail("dot_sigma_px must be > 0");
  if (tilt_min_landmarks < 2) return fail("tilt_min_landmarks must be >= 2");
  if (!(tilt_min_pitch_px > 0.0)) return fail("tilt_min_pitch_px must be > 0");
  if (!(outlier_sigma > 1.0)) return fail("outlier_sigma must be > 1");
  if (!(tilt_prior_sigma_rad > 0.0)) return fail("tilt_prior_sigma_rad must be > 0");
  if (!(tilt_max_std_rad > 0.0)) return fail("tilt_max_std_rad must be > 0");
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  return true;
}

Localizer::Localizer(LandmarkMap map, CameraModel camera, RobotConfig robot,
                     LocalizerOptions options)
    : map_(std::move(map)),
      camera_(std::move(camera)),
      robot_(std::move(robot)),
      options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) throw InputError("localizer options: " + why);
  if (!map_.IsValid(&why)) throw InputError("landmark map: " + why);
  if (!camera_.IsValid(&why)) throw InputError("camera: " + why);
}

namespace {

// Base pose parameters: x, y, yaw, roll, pitch (the base stands on the floor, z = 0).
using Params = Eigen::Matrix<double, 5, 1>;

Eigen::Isometry3d BasePose(const Params& p) {
  return MakeTransform(p(0), p(1), 0.0, p(3), p(4), p(2));
}

struct Observation {
  int landmark;                 // index into the used detections
  Eigen::Vector3d point_world;  // dot centre from the map
  Eigen::Vector2d pixel;        // measured
};

}  // namespace

std::optional<RobotPose> Localizer::LocatePlanar(const detect::Detection& d,
                                                 std::int64_t time_ns) const {
  const MapLandmark* entry = map_.Find(d.id);
  if (!entry) return std::nullopt;
  const Eigen::Vector2d* a = nullptr;
  const Eigen::Vector2d* b = nullptr;
  for (const auto& dot : d.dots) {
    if (dot.cell == 0) a = &dot.center_px;
    if (dot.cell == 3) b = &dot.center_px;
  }
  if (!a || !b) return std::nullopt;
  // In-image yaw from the (0,0) -> (3,0) direction, undistorted.
  const Eigen::Vector2d ab = camera_.Undistort(*b) - camera_.Undistort(*a);
  const double yaw_image = std::atan2(ab.y(), ab.x());
  const double camera_height_m = robot_.T_base_camera.translation().z();
  const double h = entry->z_m - camera_height_m;  // landmark above the camera
  const Eigen::Vector2d n = camera_.Undistort(d.center_px);
  const double yaw_camera = WrapAngle(entry->yaw_rad - yaw_image);
  const Eigen::Vector3d landmark_camera(h * n.x(), h * n.y(), h);
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  T_world_camera.linear() =
      Eigen::AngleAxisd(yaw_camera, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T_world_camera.translation() = Eigen::Vector3d(entry->x_m, entry->y_m, entry->z_m) -
                                 T_world_camera.linear() * landmark_camera;
  RobotPose pose;
  pose.time_ns = time_ns;
  pose.T_world_camera = T_world_camera;
  pose.T_world_base = T_world_camera * robot_.T_base_camera.inverse();
  const Eigen::Vector3d rpy = RollPitchYawFromRotation(pose.T_world_base.linear());
  pose.x_m = pose.T_world_base.translation().x();
  pose.y_m = pose.T_world_base.translation().y();
  pose.yaw_rad = rpy.z();
  pose.landmarks_used = {d.id};
  return pose;
}

std::optional<RobotPose> Localizer::Locate(
    const std::vector<detect::Detection>& detections, std::int64_t time_ns,
    const std::optional<Eigen::Vector3d>& gravity_base) const {
  // The known landmarks, and the closest one (largest pitch) for the planar guess.
  std::vector<const detect::Detection*> used;
  const detect::Detection* closest = nullptr;
  for (const auto& d : detections) {
    if (!map_.Find(d.id)) continue;
    used.push_back(&d);
    if (!closest || d.pitch_px > closest->pitch_px) closest = &d;
  }
  if (used.empty()) return std::nullopt;
  const auto planar = LocatePlanar(*closest, time_ns);
  if (!planar) return std::nullopt;

  Params p;
  p << planar->x_m, planar->y_m, planar->yaw_rad, 0.0, 0.0;
  bool estimate_tilt = false;
  if (gravity_base) {
    const Eigen::Vector3d g = gravity_base->normalized();  // points down, in the base frame
    p(4) = std::asin(std::clamp(g.x(), -1.0, 1.0));
    p(3) = std::atan2(-g.y(), -g.z());
  } else {
    estimate_tilt = static_cast<int>(used.size()) >= options_.tilt_min_landmarks ||
                    closest->pitch_px >= options_.tilt_min_pitch_px;
  }

  std::vector<char> active(used.size(), 1);
  std::vector<int> rejected;
  const Eigen::Isometry3d T_base_camera = robot_.T_base_camera;
  const auto build = [&] {
    std::vector<Observation> obs;
    for (std::size_t i = 0; i < used.size(); ++i) {
      if (!active[i]) continue;
      const MapLandmark* entry = map_.Find(used[i]->id);
      const LandmarkType* type = map_.FindType(entry->type);
      const Eigen::Isometry3d T_world_landmark = entry->T_world_landmark();
      for (const auto& dot : used[i]->dots) {
        obs.push_back({static_cast<int>(i),
                       T_world_landmark * type->CellCenter_L(CellOfBit(dot.cell)), dot.center_px});
      }
    }
    return obs;
  };
  int free = estimate_tilt ? 5 : 3;
  const auto residuals = [&](const Params& q, const std::vector<Observation>& obs,
                             Eigen::VectorXd& r) {
    const Eigen::Isometry3d T_camera_world = (BasePose(q) * T_base_camera).inverse();
    r.resize(2 * obs.size() + (estimate_tilt ? 2 : 0));
    if (estimate_tilt) {  // the level-floor prior, in the units of a dot residual
      const double w = options_.dot_sigma_px / options_.tilt_prior_sigma_rad;
      r(2 * obs.size()) = w * q(3);
      r(2 * obs.size() + 1) = w * q(4);
    }
    for (std::size_t k = 0; k < obs.size(); ++k) {
      const auto px = camera_.Project(T_camera_world * obs[k].point_world);
      if (!px) return false;
      r.segment<2>(2 * k) = *px - obs[k].pixel;
    }
    return true;
  };
  std::vector<Observation> obs;
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  const auto solve = [&] {
    obs = build();
    for (int it = 0; it < options_.max_iterations; ++it) {
      if (!residuals(p, obs, r)) return false;
      J.resize(r.size(), free);
      Eigen::VectorXd rp, rm;
      for (int j = 0; j < free; ++j) {
        const double step = j < 2 ? 1e-6 : 1e-7;
        Params plus = p, minus = p;
        plus(j) += step;
        minus(j) -= step;
        if (!residuals(plus, obs, rp) || !residuals(minus, obs, rm)) return false;
        J.col(j) = (rp - rm) / (2 * step);
      }
      const Eigen::MatrixXd H = J.transpose() * J;
      const Eigen::VectorXd delta = H.ldlt().solve(-J.transpose() * r);
      if (!delta.allFinite()) return false;
      p.head(free) += delta;
      if (delta.norm() < 1e-10) break;
    }
    return residuals(p, obs, r);
  };
  if (!solve()) return std::nullopt;
  if (estimate_tilt) {
    const Eigen::MatrixXd tilt_covariance =
        (J.transpose() * J).ldlt().solve(Eigen::MatrixXd::Identity(free, free)) *
        (options_.dot_sigma_px * options_.dot_sigma_px);
    if (std::sqrt(std::max(tilt_covariance(3, 3), tilt_covariance(4, 4))) >
        options_.tilt_max_std_rad) {
      estimate_tilt = false;  // the landmarks in view do not fix the tilt: level
      free = 3;
      p(3) = p(4) = 0.0;
      if (!solve()) return std::nullopt;
    }
  }

  // Drop a landmark whose dots disagree with the others, then solve again.
  const double limit = options_.outlier_sigma * options_.dot_sigma_px * std::sqrt(2.0);
  while (true) {
    std::vector<double> sq(used.size(), 0.0);
    std::vector<int> count(used.size(), 0);
    for (std::size_t k = 0; k < obs.size(); ++k) {
      sq[obs[k].landmark] += r.segment<2>(2 * k).squaredNorm();
      ++count[obs[k].landmark];
    }
    int worst = -1, remaining = 0;
    double worst_rms = 0.0;
    for (std::size_t i = 0; i < used.size(); ++i) {
      if (!active[i]) continue;
      ++remaining;
      const double rms = std::sqrt(sq[i] / std::max(1, count[i]));
      if (rms > worst_rms) worst_rms = rms, worst = static_cast<int>(i);
    }
    if (remaining < 2 || worst_rms <= limit) break;
    if (remaining == 2) {
      // Two that disagree: keep the closer (larger image), which the guess came from.
      for (std::size_t i = 0; i < used.size(); ++i) {
        if (active[i] && used[i] != closest) worst = static_cast<int>(i);
      }
    }
    active[worst] = 0;
    rejected.push_back(used[worst]->id);
    if (remaining - 1 < options_.tilt_min_landmarks && !gravity_base &&
        closest->pitch_px < options_.tilt_min_pitch_px && estimate_tilt) {
      return std::nullopt;  // tilt no longer observable; not worth a guess here
    }
    if (!solve()) return std::nullopt;
  }

  RobotPose pose;
  pose.time_ns = time_ns;
  pose.x_m = p(0);
  pose.y_m = p(1);
  pose.yaw_rad = WrapAngle(p(2));
  pose.roll_rad = p(3);
  pose.pitch_rad = p(4);
  pose.tilt_estimated = estimate_tilt;
  pose.T_world_base = BasePose(p);
  pose.T_world_camera = pose.T_world_base * T_base_camera;
  for (std::size_t i = 0; i < used.size(); ++i) {
    if (active[i]) pose.landmarks_used.push_back(used[i]->id);
  }
  pose.landmarks_rejected = rejected;
  pose.rms_px =
      std::sqrt(r.head(2 * obs.size()).squaredNorm() / std::max<std::size_t>(1, obs.size()));
  const Eigen::MatrixXd information =
      J.transpose() * J / (options_.dot_sigma_px * options_.dot_sigma_px);
  const Eigen::MatrixXd covariance =
      information.ldlt().solve(Eigen::MatrixXd::Identity(free, free));
  pose.covariance = covariance.topLeftCorner<3, 3>();
  return pose;
}

}  // namespace zenith::localize
