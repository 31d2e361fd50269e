#include "zenith/calib/calibration.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <ctime>
#include <sstream>

#include "calib/reprojection_residual.hpp"
#include "zenith/geometry/homography.hpp"
#include "zenith/geometry/pose.hpp"
#include "zenith/io/error.hpp"
#include "zenith/io/files.hpp"

namespace zenith::calib {

bool CalibrationOptions::IsValid(std::string* why) const {
  auto fail = [why](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (!(huber_px >= 0.0)) return fail("huber_px must be >= 0");
  if (!(outlier_rms_factor == 0.0 || outlier_rms_factor >= 1.5))
    return fail("outlier_rms_factor must be 0 or >= 1.5");
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  return true;
}

namespace {

// Homography residual in pixels, h33 = 1.
struct HomographyResidual {
  HomographyResidual(const Eigen::Vector3d& object, const Eigen::Vector2d& image)
      : X(object), x(image) {}
  template <typename T>
  bool operator()(const T* h, T* r) const {
    const T w = h[6] * X.x() + h[7] * X.y() + T(1);
    r[0] = (h[0] * X.x() + h[1] * X.y() + h[2]) / w - x.x();
    r[1] = (h[3] * X.x() + h[4] * X.y() + h[5]) / w - x.y();
    return true;
  }
  Eigen::Vector3d X;
  Eigen::Vector2d x;
};

}  // namespace

std::optional<Eigen::Matrix3d> EstimateViewHomography(
    const std::vector<Eigen::Vector3d>& object, const std::vector<Eigen::Vector2d>& image_px) {
  std::vector<Eigen::Vector2d> src;
  for (const auto& p : object) src.push_back(p.head<2>());
  auto H = FitHomography(src, image_px);
  if (!H) return std::nullopt;
  double h[8] = {(*H)(0, 0), (*H)(0, 1), (*H)(0, 2), (*H)(1, 0),
                 (*H)(1, 1), (*H)(1, 2), (*H)(2, 0), (*H)(2, 1)};
  ceres::Problem problem;
  for (std::size_t i = 0; i < object.size(); ++i) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<HomographyResidual, 2, 8>(
                                 new HomographyResidual(object[i], image_px[i])),
                             nullptr, h);
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 50;
  options.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  Eigen::Matrix3d refined;
  refined << h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], 1.0;
  if (!refined.allFinite()) return H;
  return refined;
}

namespace {

// v_ij of eq. 16: h_i^T B h_j = v_ij^T b with b = [B11 B12 B22 B13 B23 B33].
Eigen::Matrix<double, 6, 1> V(const Eigen::Matrix3d& H, int i, int j) {
  const Eigen::Vector3d hi = H.col(i), hj = H.col(j);
  Eigen::Matrix<double, 6, 1> v;
  v << hi(0) * hj(0), hi(0) * hj(1) + hi(1) * hj(0), hi(1) * hj(1), hi(2) * hj(0) + hi(0) * hj(2),
      hi(2) * hj(1) + hi(1) * hj(2), hi(2) * hj(2);
  return v;
}

}  // namespace

std::optional<Eigen::Matrix3d> IntrinsicsFromHomographies(
    const std::vector<Eigen::Matrix3d>& homographies, bool zero_skew) {
  const int n = static_cast<int>(homographies.size());
  if (n < (zero_skew ? 2 : 3)) return std::nullopt;
  // Condition the image side: N maps pixels to about unit size; N H = (N A)[r1 r2 t] and
  // N A stays upper triangular, so A = N^-1 (N A).
  double scale = 0.0;
  for (const auto& H : homographies)
    scale += std::abs(H(0, 2) / H(2, 2)) + std::abs(H(1, 2) / H(2, 2));
  scale = std::max(1.0, scale / n);
  Eigen::Matrix3d N = Eigen::Matrix3d::Identity();
  N(0, 0) = N(1, 1) = 1.0 / scale;
  Eigen::MatrixXd Vm(2 * n + (zero_skew ? 1 : 0), 6);
  for (int k = 0; k < n; ++k) {
    Eigen::Matrix3d H = N * homographies[k];
    H /= H.col(0).norm() + H.col(1).norm();  // balance the rows of V
    Vm.row(2 * k) = V(H, 0, 1).transpose();
    Vm.row(2 * k + 1) = (V(H, 0, 0) - V(H, 1, 1)).transpose();
  }
  if (zero_skew) Vm.row(2 * n) << 0, 1, 0, 0, 0, 0;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Vm, Eigen::ComputeFullV);
  const auto& sv = svd.singularValues();
  // b is determined up to scale only if the second-smallest singular value is clearly
  // above the smallest: parallel views leave a family of solutions.
  if (sv(4) < 1e-6 * sv(0) || sv(4) < 10.0 * sv(5)) return std::nullopt;
  Eigen::Matrix<double, 6, 1> b = svd.matrixV().col(5);
  if (b(0) < 0) b = -b;  // B is positive definite up to the sign of the scale
  const double B11 = b(0), B12 = b(1), B22 = b(2), B13 = b(3), B23 = b(4), B33 = b(5);
  const double d = B11 * B22 - B12 * B12;
  if (!(B11 > 0) || !(d > 0)) return std::nullopt;
  const double v0 = (B12 * B13 - B11 * B23) / d;
  const double lambda = B33 - (B13 * B13 + v0 * (B12 * B13 - B11 * B23)) / B11;
  if (!(lambda / B11 > 0)) return std::nullopt;
  const double alpha = std::sqrt(lambda / B11);
  const double beta = std::sqrt(lambda * B11 / d);
  const double gamma = -B12 * alpha * alpha * beta / lambda;
  const double u0 = gamma * v0 / beta - B13 * alpha * alpha / lambda;
  Eigen::Matrix3d An;
  An << alpha, gamma, u0, 0, beta, v0, 0, 0, 1;
  Eigen::Matrix3d A = N.inverse() * An;
  A /= A(2, 2);
  if (!A.allFinite()) return std::nullopt;
  return A;
}

std::optional<Eigen::Matrix3d> FocalLengthsFromHomographies(
    const std::vector<Eigen::Matrix3d>& homographies, int width_px, int height_px,
    bool equal_focal) {
  const int n = static_cast<int>(homographies.size());
  if (n < 1) return std::nullopt;
  const double cx = 0.5 * (width_px - 1), cy = 0.5 * (height_px - 1);
  // With the principal point moved to the origin and no skew, B = diag(1/fx^2, 1/fy^2, 1)
  // up to scale; each view gives h1' B h2 = 0 and h1' B h1 = h2' B h2, linear in
  // (1/fx^2, 1/fy^2) once B33 = 1. Pixels are scaled to about unit size first.
  const double scale = std::max(1.0, 0.5 * (width_px + height_px));
  Eigen::Matrix3d T = Eigen::Matrix3d::Identity();
  T(0, 0) = T(1, 1) = 1.0 / scale;
  T(0, 2) = -cx / scale;
  T(1, 2) = -cy / scale;
  Eigen::MatrixXd M(2 * n, equal_focal ? 1 : 2);
  Eigen::VectorXd rhs(2 * n);
  for (int k = 0; k < n; ++k) {
    Eigen::Matrix3d H = T * homographies[k];
    H /= H.col(0).norm() + H.col(1).norm();
    const Eigen::Vector3d h1 = H.col(0), h2 = H.col(1);
    const double a12 = h1.x() * h2.x(), b12 = h1.y() * h2.y(), c12 = h1.z() * h2.z();
    const double a = h1.x() * h1.x() - h2.x() * h2.x(), b = h1.y() * h1.y() - h2.y() * h2.y(),
                 c = h1.z() * h1.z() - h2.z() * h2.z();
    if (equal_focal) {
      M(2 * k, 0) = a12 + b12;
      M(2 * k + 1, 0) = a + b;
    } else {
      M.row(2 * k) << a12, b12;
      M.row(2 * k + 1) << a, b;
    }
    rhs(2 * k) = -c12;
    rhs(2 * k + 1) = -c;
  }
  const Eigen::VectorXd x = M.colPivHouseholderQr().solve(rhs);
  const double B11 = x(0), B22 = equal_focal ? x(0) : x(1);
  if (!(B11 > 0) || !(B22 > 0)) return std::nullopt;
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
  A(0, 0) = scale / std::sqrt(B11);
  A(1, 1) = scale / std::sqrt(B22);
  A(0, 2) = cx;
  A(1, 2) = cy;
  if (!A.allFinite()) return std::nullopt;
  return A;
}

Eigen::Isometry3d PoseFromHomography(const Eigen::Matrix3d& A, const Eigen::Matrix3d& H) {
  const Eigen::Matrix3d M = A.inverse() * H;
  double lambda = 1.0 / M.col(0).norm();
  if ((lambda * M.col(2)).z() < 0) lambda = -lambda;  // the board is in front of the camera
  Eigen::Matrix3d R;
  R.col(0) = lambda * M.col(0);
  R.col(1) = lambda * M.col(1);
  R.col(2) = R.col(0).cross(R.col(1));
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) R = -R;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = lambda * M.col(2);
  return T;
}

namespace {

struct Problem {
  std::array<double, kIntrinsicCount> intrinsics{};
  std::array<double, kDistortionCount> distortion{};
  std::vector<std::array<double, kPoseBlockSize>> poses;  // T_camera_board
};

std::vector<int> ConstantIntrinsics(const CalibrationOptions& o) {
  std::vector<int> c;
  if (o.fix_aspect_ratio) c.push_back(kFy);
  if (o.fix_principal_point) c.insert(c.end(), {kCx, kCy});
  if (!o.estimate_skew) c.push_back(kSkew);
  return c;
}

std::vector<int> ConstantDistortion(const CalibrationOptions& o) {
  std::vector<int> c;
  if (!o.estimate_tangential) c.insert(c.end(), {2, 3});
  if (!o.estimate_k3 && !o.rational) c.push_back(4);
  if (!o.rational) c.insert(c.end(), {5, 6, 7});
  return c;
}

struct SolveOutcome {
  ceres::Solver::Summary summary;
  std::map<std::string, double> std_dev;
};

SolveOutcome Solve(Problem& p, const std::vector<Eigen::Vector3d>& object,
                   const std::vector<View>& views, const std::vector<std::vector<char>>& keep,
                   const CalibrationOptions& o, bool covariance) {
  ceres::Problem problem;
  int residuals = 0;
  for (std::size_t v = 0; v < views.size(); ++v) {
    for (std::size_t i = 0; i < object.size(); ++i) {
      if (!keep[v][i]) continue;
      ceres::LossFunction* loss = o.huber_px > 0 ? new ceres::HuberLoss(o.huber_px) : nullptr;
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<ReprojectionResidual, 2, kIntrinsicCount,
                                          kDistortionCount, kPoseBlockSize>(
              new ReprojectionResidual(object[i], views[v].image_px[i], o.fix_aspect_ratio)),
          loss, p.intrinsics.data(), p.distortion.data(), p.poses[v].data());
      residuals += 2;
    }
  }
  problem.SetManifold(p.intrinsics.data(),
                      new ceres::SubsetManifold(kIntrinsicCount, ConstantIntrinsics(o)));
  problem.SetManifold(p.distortion.data(),
                      new ceres::SubsetManifold(kDistortionCount, ConstantDistortion(o)));
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_SCHUR;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  options.max_num_iterations = o.max_iterations;
  options.function_tolerance = 1e-12;
  options.gradient_tolerance = 1e-14;
  options.parameter_tolerance = 1e-12;
  options.num_threads = 1;
  // Poses first (eliminated by the Schur complement), then the shared camera.
  auto* ordering = new ceres::ParameterBlockOrdering;
  for (std::size_t v = 0; v < views.size(); ++v) {
    if (problem.HasParameterBlock(p.poses[v].data()))
      ordering->AddElementToGroup(p.poses[v].data(), 0);
  }
  ordering->AddElementToGroup(p.intrinsics.data(), 1);
  ordering->AddElementToGroup(p.distortion.data(), 1);
  options.linear_solver_ordering.reset(ordering);
  SolveOutcome out;
  ceres::Solve(options, &problem, &out.summary);
  if (!covariance) return out;
  ceres::Covariance::Options cov_options;
  cov_options.algorithm_type = ceres::DENSE_SVD;
  cov_options.null_space_rank = -1;  // pseudo-inverse: constant parameters get zero variance
  ceres::Covariance cov(cov_options);
  const std::vector<std::pair<const double*, const double*>> blocks = {
      {p.intrinsics.data(), p.intrinsics.data()}, {p.distortion.data(), p.distortion.data()}};
  if (!cov.Compute(blocks, &problem)) return out;
  // Ceres assumes unit residual variance; scale by the estimated pixel variance.
  const int parameters = problem.NumParameters() - static_cast<int>(ConstantIntrinsics(o).size()) -
                         static_cast<int>(ConstantDistortion(o).size());
  const double sigma2 = 2.0 * out.summary.final_cost / std::max(1, residuals - parameters);
  Eigen::Matrix<double, kIntrinsicCount, kIntrinsicCount, Eigen::RowMajor> Ci;
  Eigen::Matrix<double, kDistortionCount, kDistortionCount, Eigen::RowMajor> Cd;
  cov.GetCovarianceBlock(p.intrinsics.data(), p.intrinsics.data(), Ci.data());
  cov.GetCovarianceBlock(p.distortion.data(), p.distortion.data(), Cd.data());
  const char* intrinsic_names[] = {"fx", "fy", "cx", "cy", "skew"};
  const char* distortion_names[] = {"k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"};
  const auto constant_i = ConstantIntrinsics(o), constant_d = ConstantDistortion(o);
  for (int i = 0; i < kIntrinsicCount; ++i) {
    if (i == kFy && o.fix_aspect_ratio) {
      out.std_dev["fy"] = std::sqrt(std::max(0.0, Ci(kFx, kFx) * sigma2));
      continue;
    }
    if (std::find(constant_i.begin(), constant_i.end(), i) != constant_i.end()) continue;
    out.std_dev[intrinsic_names[i]] = std::sqrt(std::max(0.0, Ci(i, i) * sigma2));
  }
  for (int i = 0; i < kDistortionCount; ++i) {
    if (std::find(constant_d.begin(), constant_d.end(), i) != constant_d.end()) continue;
    out.std_dev[distortion_names[i]] = std::sqrt(std::max(0.0, Cd(i, i) * sigma2));
  }
  return out;
}

// Per-point residual norms under the current parameters.
std::vector<std::vector<double>> Residuals(const Problem& p,
                                           const std::vector<Eigen::Vector3d>& object,
                                           const std::vector<View>& views, bool fix_aspect) {
  std::vector<std::vector<double>> out(views.size());
  for (std::size_t v = 0; v < views.size(); ++v) {
    for (std::size_t i = 0; i < object.size(); ++i) {
      double r[2];
      ReprojectionResidual(object[i], views[v].image_px[i], fix_aspect)(
          p.intrinsics.data(), p.distortion.data(), p.poses[v].data(), r);
      out[v].push_back(std::hypot(r[0], r[1]));
    }
  }
  return out;
}

using Keep = std::vector<std::vector<char>>;  // [view][point]: used in the solve

double SumOfSquares(const std::vector<std::vector<double>>& residuals) {
  double sq = 0.0;
  for (const auto& v : residuals) {
    for (double e : v) sq += e * e;
  }
  return sq;
}

// The views whose homography can be estimated (the others are degenerate: points
// collinear), with those homographies. Throws when fewer than three are left.
void UsableViews(const std::vector<Eigen::Vector3d>& object, const std::vector<View>& all_views,
                 std::vector<View>* views, std::vector<Eigen::Matrix3d>* homographies) {
  for (const auto& view : all_views) {
    if (view.image_px.size() != object.size()) {
      throw InputError(view.name + ": " + std::to_string(view.image_px.size()) +
                       " points, the board has " + std::to_string(object.size()));
    }
    const auto H = EstimateViewHomography(object, view.image_px);
    if (!H) continue;
    views->push_back(view);
    homographies->push_back(*H);
  }
  if (views->size() < 3) {
    throw InputError("calibration needs at least 3 usable views of the board, got " +
                     std::to_string(views->size()));
  }
}

// Zhang's closed form: the intrinsics from the homographies (or, when the views leave
// the principal point poorly determined, the focal lengths with it at the image centre),
// then each view's pose; no distortion yet.
Problem ClosedFormStart(const std::vector<Eigen::Matrix3d>& homographies, int width_px,
                        int height_px, const CalibrationOptions& options) {
  auto A = IntrinsicsFromHomographies(homographies, !options.estimate_skew);
  if (!A || (*A)(0, 0) <= 0 || (*A)(1, 1) <= 0)
    A = FocalLengthsFromHomographies(homographies, width_px, height_px, options.fix_aspect_ratio);
  if (!A || (*A)(0, 0) <= 0 || (*A)(1, 1) <= 0) {
    throw InputError(
        "calibration: the views are degenerate (tilt the board in different directions, "
        "not only move it parallel to the image)");
  }
  Problem p;
  p.intrinsics = {(*A)(0, 0), (*A)(1, 1), (*A)(0, 2), (*A)(1, 2),
                  options.estimate_skew ? (*A)(0, 1) : 0.0};
  if (options.fix_aspect_ratio)
    p.intrinsics[kFy] = p.intrinsics[kFx] = 0.5 * ((*A)(0, 0) + (*A)(1, 1));
  if (options.fix_principal_point) {
    p.intrinsics[kCx] = (width_px - 1) / 2.0;
    p.intrinsics[kCy] = (height_px - 1) / 2.0;
  }
  Eigen::Matrix3d A0;
  A0 << p.intrinsics[kFx], p.intrinsics[kSkew], p.intrinsics[kCx], 0, p.intrinsics[kFy],
      p.intrinsics[kCy], 0, 0, 1;
  for (const auto& H : homographies) p.poses.push_back(ToPoseBlock(PoseFromHomography(A0, H)));
  return p;
}

// Drops the points whose residual exceeds outlier_rms_factor times the RMS, and whole
// views left with fewer than half their points. Returns the points dropped.
int DropOutliers(const Problem& p, const std::vector<Eigen::Vector3d>& object,
                 const std::vector<View>& views, const CalibrationOptions& options, Keep* keep) {
  const auto residuals = Residuals(p, object, views, options.fix_aspect_ratio);
  const double limit =
      options.outlier_rms_factor *
      std::sqrt(SumOfSquares(residuals) / std::max<std::size_t>(1, views.size() * object.size()));
  int dropped = 0;
  for (std::size_t v = 0; v < views.size(); ++v) {
    int kept = 0;
    for (std::size_t i = 0; i < object.size(); ++i) {
      (*keep)[v][i] = residuals[v][i] <= limit;
      kept += (*keep)[v][i];
      dropped += !(*keep)[v][i];
    }
    if (2 * kept < static_cast<int>(object.size()))
      std::fill((*keep)[v].begin(), (*keep)[v].end(), 0);
  }
  return dropped;
}

// Each view's pose and residual over the points kept; the totals into the summary.
// Returns the sum of squared residuals.
double ReportViews(const Problem& p, const std::vector<Eigen::Vector3d>& object,
                   const std::vector<View>& views, const Keep& keep, bool fix_aspect,
                   CalibrationResult* result) {
  const auto residuals = Residuals(p, object, views, fix_aspect);
  double sq = 0.0;
  for (std::size_t v = 0; v < views.size(); ++v) {
    ViewReport report;
    report.name = views[v].name;
    double view_sq = 0.0;
    for (std::size_t i = 0; i < object.size(); ++i) {
      if (!keep[v][i]) continue;
      view_sq += residuals[v][i] * residuals[v][i];
      ++report.points;
    }
    report.used = report.points > 0;
    report.rms_px = report.points ? std::sqrt(view_sq / report.points) : 0.0;
    report.T_camera_board = FromPoseBlock(p.poses[v]);
    sq += view_sq;
    result->summary.points_used += report.points;
    result->summary.views_used += report.used;
    result->views.push_back(report);
  }
  return sq;
}

CameraModel CameraOf(const Problem& p, int width_px, int height_px,
                     const CalibrationOptions& options) {
  CameraModel c;
  c.width_px = width_px;
  c.height_px = height_px;
  c.fx_px = p.intrinsics[kFx];
  c.fy_px = options.fix_aspect_ratio ? p.intrinsics[kFx] : p.intrinsics[kFy];
  c.cx_px = p.intrinsics[kCx];
  c.cy_px = p.intrinsics[kCy];
  c.skew_px = p.intrinsics[kSkew];
  c.distortion_model =
      options.rational ? DistortionModel::kRationalPolynomial : DistortionModel::kPlumbBob;
  for (int i = 0; i < kDistortionCount; ++i) c.distortion[i] = p.distortion[i];
  return c;
}

}  // namespace

CalibrationResult Calibrate(const Board& board, const std::vector<View>& all_views, int width_px,
                            int height_px, const CalibrationOptions& options) {
  std::string why;
  if (!board.IsValid(&why)) throw InputError("calibration board: " + why);
  if (!options.IsValid(&why)) throw InputError("calibration options: " + why);
  if (width_px <= 0 || height_px <= 0) throw InputError("calibration: image size must be positive");
  const auto start = std::chrono::steady_clock::now();
  const std::vector<Eigen::Vector3d> object = board.ObjectPoints();
  std::vector<View> views;
  std::vector<Eigen::Matrix3d> homographies;
  UsableViews(object, all_views, &views, &homographies);
  Problem p = ClosedFormStart(homographies, width_px, height_px, options);
  const double initial_sq = SumOfSquares(Residuals(p, object, views, options.fix_aspect_ratio));

  // Levenberg-Marquardt over everything; with outlier rejection, once more without them
  // (the covariance from the last solve only).
  CalibrationResult result;
  Keep keep(views.size(), std::vector<char>(object.size(), 1));
  const bool reject = options.outlier_rms_factor > 0;
  SolveOutcome outcome =
      Solve(p, object, views, keep, options, options.compute_covariance && !reject);
  result.summary.initial_cost = outcome.summary.initial_cost;
  int iterations = static_cast<int>(outcome.summary.iterations.size());
  if (reject) {
    result.summary.outliers_removed = DropOutliers(p, object, views, options, &keep);
    outcome = Solve(p, object, views, keep, options, options.compute_covariance);
    iterations += static_cast<int>(outcome.summary.iterations.size());
  }

  const double sq = ReportViews(p, object, views, keep, options.fix_aspect_ratio, &result);
  if (result.summary.views_used < 3)
    throw InputError("calibration: fewer than 3 views left after outlier rejection");
  result.camera = CameraOf(p, width_px, height_px, options);
  result.std_dev = outcome.std_dev;
  CalibrationSummary& s = result.summary;
  s.iterations = iterations;
  s.final_cost = outcome.summary.final_cost;
  s.initial_rms_px = std::sqrt(initial_sq / static_cast<double>(views.size() * object.size()));
  s.rms_px = std::sqrt(sq / std::max(1, s.points_used));
  s.termination = outcome.summary.message;
  s.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

std::string CalibrationSummary::BriefReport() const {
  std::ostringstream out;
  out << "calibration: RMS " << rms_px << " px (initial " << initial_rms_px << " px), "
      << views_used << " views, " << points_used << " points, " << iterations << " iterations, "
      << termination;
  return out.str();
}

std::string CalibrationSummary::FullReport() const {
  std::ostringstream out;
  out << "Calibration summary\n"
      << "  views used          " << views_used << "\n"
      << "  points used         " << points_used << "\n"
      << "  outliers removed    " << outliers_removed << "\n"
      << "  iterations          " << iterations << "\n"
      << "  initial cost        " << initial_cost << " px^2\n"
      << "  final cost          " << final_cost << " px^2\n"
      << "  RMS after init      " << initial_rms_px << " px\n"
      << "  RMS                 " << rms_px << " px\n"
      << "  time                " << solve_seconds << " s\n"
      << "  termination         " << termination << "\n";
  return out.str();
}

void SaveCalibration(const CalibrationResult& r, const std::string& camera_name,
                     const std::string& path) {
  std::ostringstream extra;
  char date[32];
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", &utc);
  extra << "rms_reprojection_error_px: " << FormatDouble(r.summary.rms_px) << "\n"
        << "num_views: " << r.summary.views_used << "\n"
        << "calibration_date: \"" << date << "\"\n"
        << "standard_deviations: {";
  bool first = true;
  for (const auto& [name, sigma] : r.std_dev) {
    extra << (first ? "" : ", ") << name << ": " << FormatDouble(sigma);
    first = false;
  }
  extra << "}\n";
  CameraModel camera = r.camera;
  camera.name = camera_name;
  SaveCameraInfo(camera, path, extra.str());
}

}  // namespace zenith::calib
