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
  // The image's corners and edge midpoints, undistorted.
  const double w = camera_.width_px - 1.0, h = camera_.height_px - 1.0;
  for (const Eigen::Vector2d& px :
       {Eigen::Vector2d(0, 0), Eigen::Vector2d(w, 0), Eigen::Vector2d(0, h), Eigen::Vector2d(w, h),
        Eigen::Vector2d(0.5 * w, 0), Eigen::Vector2d(0.5 * w, h), Eigen::Vector2d(0, 0.5 * h),
        Eigen::Vector2d(w, 0.5 * h)})
    image_radius_normalized_ = std::max(image_radius_normalized_, camera_.Undistort(px).norm());
}

void Localizer::AddLandmark(const MapLandmark& landmark) {
  if (map_.Find(landmark.id))
    throw InputError("landmark " + std::to_string(landmark.id) + ": already in the map");
  LandmarkMap alone;
  alone.landmark_types = map_.landmark_types;
  alone.landmarks = {landmark};
  std::string why;
  if (!alone.IsValid(&why)) throw InputError("landmark map: " + why);
  map_.landmarks.push_back(landmark);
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
  double weight;                // dot_sigma_px over the dot's own standard deviation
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

namespace {

// One joint fit: the dots of the landmarks in use, the base pose fitted to them by
// Gauss-Newton, and what the fit says about itself.
class JointFit {
 public:
  JointFit(const LandmarkMap& map, const CameraModel& camera,
           const Eigen::Isometry3d& T_base_camera, const LocalizerOptions& options,
           std::vector<const detect::Detection*> used)
      : map_(map),
        camera_(camera),
        T_base_camera_(T_base_camera),
        options_(options),
        used_(std::move(used)),
        active_(used_.size(), 1) {}

  // Fits the free parameters of p (x, y, yaw; and roll, pitch when estimate_tilt) over the
  // active landmarks' dots. False when a dot leaves the image or the step is singular.
  bool Solve(Params* p, bool estimate_tilt, LocateSummary* summary) {
    estimate_tilt_ = estimate_tilt;
    free_ = estimate_tilt ? 5 : 3;
    summary->converged = false;
    CollectDots();
    for (int it = 0; it < options_.max_iterations; ++it) {
      if (!Jacobian(*p)) return false;
      const double cost = r_.squaredNorm();
      const Eigen::MatrixXd H = J_.transpose() * J_;
      Eigen::VectorXd delta = H.ldlt().solve(-J_.transpose() * r_);
      if (!delta.allFinite()) return false;
      // A step that raises the cost (far from the optimum, or landmarks of a map that
      // disagree) is halved until it does not: Gauss-Newton never walks away.
      Params trial = *p;
      bool lower = false;
      for (int halving = 0; halving < 30 && !lower; ++halving) {
        if (halving) delta *= 0.5;
        trial.head(free_) = p->head(free_) + delta;
        lower = Residuals(trial, &plus_r_) && plus_r_.squaredNorm() <= cost;
      }
      ++summary->iterations;
      if (!lower) {  // no step lowers the cost: at the minimum, to rounding
        summary->converged = true;
        break;
      }
      *p = trial;
      if (delta.norm() < 1e-10) {
        summary->converged = true;
        break;
      }
    }
    return Residuals(*p, &r_);
  }

  // Whether the landmarks in view fix the tilt: its standard deviation from the fit.
  bool TiltIsObservable() const {
    const Eigen::MatrixXd covariance = Covariance();
    return std::sqrt(std::max(covariance(3, 3), covariance(4, 4))) <= options_.tilt_max_std_rad;
  }

  // The active landmark whose dots fit worst, when it fits worse than outlier_sigma and
  // at least two are active; with exactly two, the one that is not `keep`.
  std::optional<std::size_t> Disagreeing(const detect::Detection* keep) const {
    const double limit = options_.outlier_sigma * options_.dot_sigma_px * std::sqrt(2.0);
    std::vector<double> sq(used_.size(), 0.0);
    std::vector<int> count(used_.size(), 0);
    for (std::size_t k = 0; k < dots_.size(); ++k) {
      sq[dots_[k].landmark] += r_.segment<2>(2 * k).squaredNorm();
      ++count[dots_[k].landmark];
    }
    std::optional<std::size_t> worst;
    int remaining = 0;
    double worst_rms = 0.0;
    for (std::size_t i = 0; i < used_.size(); ++i) {
      if (!active_[i]) continue;
      ++remaining;
      const double rms = std::sqrt(sq[i] / std::max(1, count[i]));
      if (rms > worst_rms) worst_rms = rms, worst = i;
    }
    if (remaining < 2 || worst_rms <= limit) return std::nullopt;
    if (remaining == 2) {  // two that disagree: keep `keep` (the closer, larger image)
      for (std::size_t i = 0; i < used_.size(); ++i) {
        if (active_[i] && used_[i] != keep) worst = i;
      }
    }
    return worst;
  }
  void Drop(std::size_t landmark) { active_[landmark] = 0; }
  int ActiveCount() const {
    return static_cast<int>(std::count(active_.begin(), active_.end(), 1));
  }

  // Over the free parameters, from the last Jacobian and the pixel noise.
  Eigen::MatrixXd Covariance() const {
    const Eigen::MatrixXd information =
        J_.transpose() * J_ / (options_.dot_sigma_px * options_.dot_sigma_px);
    return information.ldlt().solve(Eigen::MatrixXd::Identity(free_, free_));
  }
  double DotRms_px() const {
    double sum = 0.0;
    for (std::size_t k = 0; k < dots_.size(); ++k)
      sum += r_.segment<2>(2 * k).squaredNorm() / (dots_[k].weight * dots_[k].weight);
    return std::sqrt(sum / std::max<std::size_t>(1, dots_.size()));
  }
  std::vector<int> ActiveIds() const {
    std::vector<int> ids;
    for (std::size_t i = 0; i < used_.size(); ++i)
      if (active_[i]) ids.push_back(used_[i]->id);
    return ids;
  }
  int IdOf(std::size_t landmark) const { return used_[landmark]->id; }

 private:
  void CollectDots() {
    dots_.clear();
    for (std::size_t i = 0; i < used_.size(); ++i) {
      if (!active_[i]) continue;
      const MapLandmark* entry = map_.Find(used_[i]->id);
      const LandmarkType* type = map_.FindType(entry->type);
      const Eigen::Isometry3d T_world_landmark = entry->T_world_landmark();
      const double sigma = used_[i]->dot_sigma_px;
      const double weight = sigma > 0.0 ? options_.dot_sigma_px / sigma : 1.0;
      for (const auto& dot : used_[i]->dots) {
        dots_.push_back({static_cast<int>(i),
                         T_world_landmark * type->CellCenter_L(CellOfBit(dot.cell)), dot.center_px,
                         weight});
      }
    }
  }

  // Reprojection residuals of the dots, each in units of dot_sigma_px (weighted by the
  // detection's own dot_sigma_px where it has one), then (estimating tilt) the level-floor
  // prior in the same units.
  bool Residuals(const Params& q, Eigen::VectorXd* r) const {
    const Eigen::Isometry3d T_camera_world = (BasePose(q) * T_base_camera_).inverse();
    r->resize(2 * dots_.size() + (estimate_tilt_ ? 2 : 0));
    if (estimate_tilt_) {
      const double w = options_.dot_sigma_px / options_.tilt_prior_sigma_rad;
      (*r)(2 * dots_.size()) = w * q(3);
      (*r)(2 * dots_.size() + 1) = w * q(4);
    }
    for (std::size_t k = 0; k < dots_.size(); ++k) {
      const auto px = camera_.Project(T_camera_world * dots_[k].point_world);
      if (!px) return false;
      r->segment<2>(2 * k) = dots_[k].weight * (*px - dots_[k].pixel);
    }
    return true;
  }

  // The residuals at q and their Jacobian over the free parameters, by central
  // differences (checked against the exact derivatives in localize_test).
  bool Jacobian(const Params& q) {
    if (!Residuals(q, &r_)) return false;
    J_.resize(r_.size(), free_);
    for (int j = 0; j < free_; ++j) {
      const double step = j < 2 ? 1e-6 : 1e-7;  // metres, radians
      Params plus = q, minus = q;
      plus(j) += step;
      minus(j) -= step;
      if (!Residuals(plus, &plus_r_) || !Residuals(minus, &minus_r_)) return false;
      J_.col(j) = (plus_r_ - minus_r_) / (2 * step);
    }
    return true;
  }

  const LandmarkMap& map_;
  const CameraModel& camera_;
  const Eigen::Isometry3d T_base_camera_;
  const LocalizerOptions& options_;
  std::vector<const detect::Detection*> used_;
  std::vector<char> active_;
  std::vector<Observation> dots_;
  bool estimate_tilt_ = false;
  int free_ = 3;
  Eigen::VectorXd r_, plus_r_, minus_r_;  // kept: no allocation per iteration
  Eigen::MatrixXd J_;
};

}  // namespace

std::optional<RobotPose> Localizer::Locate(const std::vector<detect::Detection>& detections,
                                           std::int64_t time_ns,
                                           const std::optional<Eigen::Vector3d>& gravity_base,
                                           LocateSummary* summary_out) const {
  LocateSummary local;
  LocateSummary& summary = summary_out ? *summary_out : local;
  summary = {};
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

  // The tilt: from the IMU, estimated when the geometry may fix it, or level.
  Params p;
  p << planar->x_m, planar->y_m, planar->yaw_rad, 0.0, 0.0;
  bool estimate_tilt = false;
  if (gravity_base) {
    const Eigen::Vector3d g = gravity_base->normalized();  // points down, in the base frame
    p(4) = std::asin(std::clamp(g.x(), -1.0, 1.0));
    p(3) = std::atan2(-g.y(), -g.z());
    summary.tilt = LocateSummary::Tilt::kFromImu;
  } else {
    estimate_tilt = static_cast<int>(used.size()) >= options_.tilt_min_landmarks ||
                    closest->pitch_px >= options_.tilt_min_pitch_px;
  }
  JointFit fit(map_, camera_, robot_.T_base_camera, options_, used);
  if (!fit.Solve(&p, estimate_tilt, &summary)) return std::nullopt;
  if (estimate_tilt && !fit.TiltIsObservable()) {
    estimate_tilt = false;  // the landmarks in view do not fix the tilt: level
    summary.tilt = LocateSummary::Tilt::kNotObservable;
    p(3) = p(4) = 0.0;
    if (!fit.Solve(&p, false, &summary)) return std::nullopt;
  }
  if (estimate_tilt) summary.tilt = LocateSummary::Tilt::kEstimated;

  // Drop a landmark whose dots disagree with the others, then solve again.
  while (const auto worst = fit.Disagreeing(closest)) {
    fit.Drop(*worst);
    summary.landmarks_rejected.push_back(fit.IdOf(*worst));
    if (fit.ActiveCount() < options_.tilt_min_landmarks && !gravity_base &&
        closest->pitch_px < options_.tilt_min_pitch_px && estimate_tilt) {
      return std::nullopt;  // tilt no longer observable; not worth a guess here
    }
    if (!fit.Solve(&p, estimate_tilt, &summary)) return std::nullopt;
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
  pose.T_world_camera = pose.T_world_base * robot_.T_base_camera;
  pose.landmarks_used = fit.ActiveIds();
  pose.landmarks_rejected = summary.landmarks_rejected;
  pose.rms_px = fit.DotRms_px();
  pose.covariance = fit.Covariance().topLeftCorner<3, 3>();
  return pose;
}

}  // namespace zenith::localize
