// Calibration: closed form, synthetic known answers with noise, OpenCV's sample
// chessboards next to cv::calibrateCamera, and bad input.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "support/ordered_draws.hpp"
#include "zenith/calib/calibration.hpp"
#include "zenith/geometry/pose.hpp"
#include "zenith/io/error.hpp"

namespace zenith::calib {
namespace {

CameraModel TrueCamera() {
  CameraModel c;
  c.width_px = 640;
  c.height_px = 480;
  c.fx_px = 520.0;
  c.fy_px = 515.0;
  c.cx_px = 327.0;
  c.cy_px = 236.0;
  c.distortion = {-0.25, 0.09, 0.0012, -0.0008, 0.0, 0, 0, 0};
  return c;
}

// Views of a 9 x 6 board, 25 mm squares, tilted up to ~35 degrees, about 0.5 m away.
std::vector<View> SyntheticViews(const CameraModel& camera, const Board& board, int count,
                                 double noise_px, std::uint64_t seed, bool parallel = false) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_px);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<View> views;
  const Eigen::Vector3d centre(4 * board.square_m, 2.5 * board.square_m, 0);
  while (static_cast<int>(views.size()) < count) {
    const double tilt = parallel ? 0.0 : 0.6;
    // One draw per statement, the last argument first (test/support/ordered_draws.hpp).
    const double yaw = parallel ? 0.0 : 0.3 * unit(rng);
    const double pitch = tilt * unit(rng), roll = tilt * unit(rng);
    const double z = 0.45 + 0.1 * unit(rng), y = 0.04 * unit(rng), x = 0.05 * unit(rng);
    Eigen::Isometry3d T = MakeTransform(x, y, z, roll, pitch, yaw);
    T = T * Eigen::Translation3d(-centre);
    View view;
    view.name = "synthetic" + std::to_string(views.size());
    bool inside = true;
    for (const auto& X : board.ObjectPoints()) {
      const auto px = camera.Project(T * X);
      if (!px || px->x() < 5 || px->y() < 5 || px->x() > 634 || px->y() > 474) inside = false;
      if (px) view.image_px.push_back(*px + test::DrawVector2(noise, rng));
    }
    if (inside) views.push_back(view);
  }
  return views;
}

TEST(CalibrationClosedForm, RecoversIntrinsicsFromExactHomographies) {
  CameraModel camera = TrueCamera();
  camera.distortion = {};
  const Board board;
  std::vector<Eigen::Matrix3d> homographies;
  for (const auto& view : SyntheticViews(camera, board, 5, 0.0, 3)) {
    homographies.push_back(*EstimateViewHomography(board.ObjectPoints(), view.image_px));
  }
  const auto A = IntrinsicsFromHomographies(homographies, false);
  ASSERT_TRUE(A.has_value());
  EXPECT_NEAR((*A)(0, 0), camera.fx_px, 1e-3);
  EXPECT_NEAR((*A)(1, 1), camera.fy_px, 1e-3);
  EXPECT_NEAR((*A)(0, 2), camera.cx_px, 1e-3);
  EXPECT_NEAR((*A)(1, 2), camera.cy_px, 1e-3);
  EXPECT_NEAR((*A)(0, 1), 0.0, 1e-4);
}

// Known answer with 0.2 px corner noise: every parameter within 4 of its own standard
// deviations (from the covariance), and the residual RMS matches the injected noise.
TEST(Calibration, SyntheticKnownAnswerWithinNoiseDerivedTolerances) {
  const CameraModel truth = TrueCamera();
  const Board board;
  constexpr double kNoisePx = 0.2;
  const auto views = SyntheticViews(truth, board, 15, kNoisePx, 11);
  CalibrationOptions options;
  const CalibrationResult r = Calibrate(board, views, 640, 480, options);
  const CameraModel& c = r.camera;
  const auto within = [&](const char* name, double estimate, double expected) {
    ASSERT_TRUE(r.std_dev.count(name)) << name;
    const double sigma = r.std_dev.at(name);
    EXPECT_GT(sigma, 0.0) << name;
    EXPECT_LE(std::abs(estimate - expected), 4.0 * sigma)
        << name << " " << estimate << " vs " << expected;
  };
  within("fx", c.fx_px, truth.fx_px);
  within("fy", c.fy_px, truth.fy_px);
  within("cx", c.cx_px, truth.cx_px);
  within("cy", c.cy_px, truth.cy_px);
  within("k1", c.distortion[0], truth.distortion[0]);
  within("k2", c.distortion[1], truth.distortion[1]);
  within("p1", c.distortion[2], truth.distortion[2]);
  within("p2", c.distortion[3], truth.distortion[3]);
  // RMS of 2-D residuals = noise * sqrt(2) * sqrt(1 - parameters / residuals).
  const double points = 15 * 54, parameters = 8 + 15 * 6;
  const double expected_rms = kNoisePx * std::sqrt(2.0) * std::sqrt(1 - parameters / (2 * points));
  EXPECT_NEAR(r.summary.rms_px, expected_rms, 0.1 * expected_rms);
  EXPECT_LT(r.summary.rms_px, r.summary.initial_rms_px);
  EXPECT_EQ(r.summary.views_used, 15);
}

TEST(Calibration, OutlierCornersAreRejected) {
  const CameraModel truth = TrueCamera();
  const Board board;
  auto views = SyntheticViews(truth, board, 12, 0.1, 5);
  views[3].image_px[10] += Eigen::Vector2d(8, -6);
  views[7].image_px[40] += Eigen::Vector2d(-5, 9);
  CalibrationOptions options;
  options.outlier_rms_factor = 5.0;
  const CalibrationResult r = Calibrate(board, views, 640, 480, options);
  EXPECT_EQ(r.summary.outliers_removed, 2);
  EXPECT_NEAR(r.camera.fx_px, truth.fx_px, 1.0);
  EXPECT_LT(r.summary.rms_px, 0.2);
}

TEST(Calibration, BadInputIsAClearError) {
  const Board board;
  const auto views = SyntheticViews(TrueCamera(), board, 5, 0.1, 1);
  EXPECT_THROW(Calibrate(board, {views[0], views[1]}, 640, 480, {}), InputError);  // < 3 views
  auto short_view = views;
  short_view[0].image_px.pop_back();
  EXPECT_THROW(Calibrate(board, short_view, 640, 480, {}), InputError);
  // All views parallel to the image plane: the intrinsics are not determined.
  const auto parallel = SyntheticViews(TrueCamera(), board, 6, 0.0, 2, true);
  try {
    Calibrate(board, parallel, 640, 480, {});
    FAIL() << "parallel views accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("degenerate"), std::string::npos) << e.what();
  }
  Board bad = board;
  bad.square_m = -1;
  EXPECT_THROW(Calibrate(bad, views, 640, 480, {}), InputError);
}

// The views of OpenCV's sample chessboards left01..left14 (there is no left10).
std::vector<View> OpenCvSampleViews(const Board& board) {
  const std::string folder = "/usr/share/doc/opencv-doc/examples/data/";
  std::vector<View> views;
  for (int i = 1; i <= 14; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "left%02d.jpg", i);
    const std::string path = folder + name;
    if (!std::filesystem::exists(path)) continue;
    const cv::Mat grey = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (grey.empty()) continue;
    if (auto corners = DetectPattern(grey, board)) views.push_back({name, *corners});
  }
  return views;
}

// Our calibration with the model OpenCV's sample result was made with: fixed aspect
// ratio, k3.
CalibrationOptions OpenCvSampleModel() {
  CalibrationOptions options;
  options.fix_aspect_ratio = true;
  options.estimate_k3 = true;
  return options;
}

// cv::calibrateCamera on the same corners, fixed aspect ratio (k3 estimated).
double OpenCvRms(const Board& board, const std::vector<View>& views, cv::Mat* K) {
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image;
  for (const auto& v : views) {
    object.emplace_back();
    for (const auto& X : board.ObjectPoints()) object.back().emplace_back(X.x(), X.y(), 0.f);
    image.emplace_back();
    for (const auto& p : v.image_px)
      image.back().emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  }
  *K = cv::Mat::eye(3, 3, CV_64F);
  cv::Mat D;
  std::vector<cv::Mat> rvecs, tvecs;
  return cv::calibrateCamera(object, image, cv::Size(640, 480), *K, D, rvecs, tvecs,
                             cv::CALIB_FIX_ASPECT_RATIO);
}

// Every 12 of the 13 views: some of these subsets leave the principal point poorly
// determined for the closed form (dropping left02, left05 or left11 once made it refuse
// them as degenerate); the refinement from the image centre must still reach OpenCV's
// optimum.
TEST(Calibration, EveryTwelveOfOpenCvsThirteenViewsAgreeWithCalibrateCamera) {
  const Board board{Pattern::kChessboard, 6, 9, 1.0};
  const std::vector<View> all = OpenCvSampleViews(board);
  ASSERT_GE(all.size(), 10u) << "OpenCV samples missing: install opencv-doc";
  CalibrationOptions options = OpenCvSampleModel();
  options.compute_covariance = false;
  for (std::size_t skip = 0; skip < all.size(); ++skip) {
    std::vector<View> views = all;
    views.erase(views.begin() + static_cast<long>(skip));
    cv::Mat K;
    const double cv_rms = OpenCvRms(board, views, &K);
    const CalibrationResult ours = Calibrate(board, views, 640, 480, options);
    EXPECT_LE(ours.summary.rms_px, cv_rms + 0.002) << "without " << all[skip].name;
    EXPECT_NEAR(ours.camera.fx_px, K.at<double>(0, 0), 0.005 * K.at<double>(0, 0))
        << "without " << all[skip].name;
  }
}

// OpenCV's sample chessboards (Debian opencv-doc), which nobody here made: our corners,
// then our calibration and cv::calibrateCamera on the same corners with the same model
// (fixed aspect ratio, k3), as OpenCV's own stored result for these images was made.
TEST(Calibration, OpenCvSampleChessboardsAgreeWithCalibrateCamera) {
  const Board board{Pattern::kChessboard, 6, 9, 1.0};
  const std::vector<View> views = OpenCvSampleViews(board);
  ASSERT_GE(views.size(), 10u) << "OpenCV samples missing: install opencv-doc";

  const CalibrationOptions options = OpenCvSampleModel();
  const auto start = std::chrono::steady_clock::now();
  const CalibrationResult ours = Calibrate(board, views, 640, 480, options);
  const double our_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  cv::Mat K;
  const auto cv_start = std::chrono::steady_clock::now();
  const double cv_rms = OpenCvRms(board, views, &K);
  const double cv_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - cv_start).count();

  std::printf("ours:   RMS %.5f px fx %.2f fy %.2f cx %.2f cy %.2f (%.1f ms)\n",
              ours.summary.rms_px, ours.camera.fx_px, ours.camera.fy_px, ours.camera.cx_px,
              ours.camera.cy_px, our_s * 1e3);
  std::printf("OpenCV: RMS %.5f px fx %.2f fy %.2f cx %.2f cy %.2f (%.1f ms); time ratio %.2f\n",
              cv_rms, K.at<double>(0, 0), K.at<double>(1, 1), K.at<double>(0, 2),
              K.at<double>(1, 2), cv_s * 1e3, our_s / cv_s);
  EXPECT_LE(ours.summary.rms_px, cv_rms + 0.001);
  EXPECT_NEAR(ours.camera.fx_px, K.at<double>(0, 0), 0.005 * K.at<double>(0, 0));
  EXPECT_NEAR(ours.camera.fy_px, K.at<double>(1, 1), 0.005 * K.at<double>(1, 1));
  EXPECT_NEAR(ours.camera.cx_px, K.at<double>(0, 2), 0.005 * K.at<double>(0, 2));
  EXPECT_NEAR(ours.camera.cy_px, K.at<double>(1, 2), 0.005 * K.at<double>(1, 2));
  // OpenCV's stored result for these images: fx = fy = 535.9, cx = 342.3, cy = 235.6.
  EXPECT_NEAR(ours.camera.fx_px, 535.9, 0.01 * 535.9);
  EXPECT_NEAR(ours.camera.cx_px, 342.3, 0.01 * 342.3);
  EXPECT_NEAR(ours.camera.cy_px, 235.6, 0.01 * 235.6);
  for (const char* name : {"fx", "cx", "cy", "k1", "k2", "k3"})
    EXPECT_GT(ours.std_dev.count(name), 0u) << name;
}

}  // namespace
}  // namespace zenith::calib

#include <ceres/autodiff_cost_function.h>
#include <ceres/rotation.h>

#include <opencv2/calib3d.hpp>

#include "zenith/camera_model/projection.hpp"

namespace zenith {
namespace {

// A board point through a pose block (angle-axis, translation) and the shared projection.
struct ProjectBoardPoint {
  explicit ProjectBoardPoint(const Eigen::Vector3d& point) : X(point) {}
  template <typename T>
  bool operator()(const T* pose, const T* intrinsics, const T* d, T* pixel) const {
    const T board[3] = {T(X.x()), T(X.y()), T(X.z())};
    T p[3];
    ceres::AngleAxisRotatePoint(pose, board, p);
    for (int i = 0; i < 3; ++i) p[i] += pose[3 + i];
    ProjectToPixel(intrinsics, d, p, false, pixel);
    return true;
  }
  Eigen::Vector3d X;
};

// The one projection that calibration, mapping and localization share, and its automatic
// derivatives, against OpenCV's own (cv::projectPoints, analytic Jacobian): a separate
// implementation of the same model, over points across the image, with strong rational
// distortion.
TEST(Projection, ValuesAndDerivativesMatchOpenCv) {
  const double pose[6] = {0.2, -0.3, 0.1, 0.02, -0.01, 0.5};
  const double intrinsics[kIntrinsicCount] = {520, 515, 327, 236, 0.0};  // OpenCV has no skew
  const double d[kDistortionCount] = {-0.3, 0.1, 0.002, -0.001, 0.02, 0.01, 0.003, 0.001};
  const cv::Mat K = (cv::Mat_<double>(3, 3) << intrinsics[kFx], 0, intrinsics[kCx], 0,
                     intrinsics[kFy], intrinsics[kCy], 0, 0, 1);
  const cv::Mat D(1, kDistortionCount, CV_64F, const_cast<double*>(d));
  const cv::Mat rvec = (cv::Mat_<double>(3, 1) << pose[0], pose[1], pose[2]);
  const cv::Mat tvec = (cv::Mat_<double>(3, 1) << pose[3], pose[4], pose[5]);
  int points = 0;
  for (double x : {-0.1, 0.0, 0.13}) {
    for (double y : {-0.07, 0.05}) {
      const std::vector<cv::Point3d> object = {{x, y, 0.0}};
      std::vector<cv::Point2d> image;
      cv::Mat J_cv;  // 2 x (rvec 3, tvec 3, fx fy, cx cy, k1..k6)
      cv::projectPoints(object, rvec, tvec, K, D, image, J_cv);
      ASSERT_EQ(J_cv.cols, 10 + kDistortionCount);

      ceres::AutoDiffCostFunction<ProjectBoardPoint, 2, 6, kIntrinsicCount, kDistortionCount> cost(
          new ProjectBoardPoint(Eigen::Vector3d(x, y, 0.0)));
      double pixel[2];
      double J_pose[2 * 6], J_intrinsics[2 * kIntrinsicCount], J_d[2 * kDistortionCount];
      const double* parameters[] = {pose, intrinsics, d};
      double* jacobians[] = {J_pose, J_intrinsics, J_d};
      ASSERT_TRUE(cost.Evaluate(parameters, pixel, jacobians));
      EXPECT_NEAR(pixel[0], image[0].x, 1e-9);
      EXPECT_NEAR(pixel[1], image[0].y, 1e-9);
      // Column by column in OpenCV's order; every derivative to 1e-6 of its size.
      for (int row = 0; row < 2; ++row) {
        const auto expect = [&](double ours, int cv_col, const char* what) {
          const double theirs = J_cv.at<double>(row, cv_col);
          EXPECT_NEAR(ours, theirs, 1e-6 * std::max(1.0, std::abs(theirs)))
              << what << " row " << row << " at (" << x << ", " << y << ")";
        };
        for (int i = 0; i < 6; ++i) expect(J_pose[row * 6 + i], i, "pose");
        expect(J_intrinsics[row * kIntrinsicCount + kFx], 6, "fx");
        expect(J_intrinsics[row * kIntrinsicCount + kFy], 7, "fy");
        expect(J_intrinsics[row * kIntrinsicCount + kCx], 8, "cx");
        expect(J_intrinsics[row * kIntrinsicCount + kCy], 9, "cy");
        for (int i = 0; i < kDistortionCount; ++i)
          expect(J_d[row * kDistortionCount + i], 10 + i, "distortion");
      }
      ++points;
    }
  }
  EXPECT_EQ(points, 6);
}

// CameraModel::Project is the same projection.
TEST(Projection, CameraModelProjectsAsTheTemplate) {
  CameraModel camera = MakeIdealCamera(640, 480, 410.0);
  camera.distortion_model = DistortionModel::kRationalPolynomial;
  camera.distortion = {-0.28, 0.09, 0.001, -0.002, 0.01, 0.2, 0.01, 0.001};
  camera.skew_px = 0.4;
  const double intrinsics[kIntrinsicCount] = {camera.fx_px, camera.fy_px, camera.cx_px,
                                              camera.cy_px, camera.skew_px};
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0.3, -0.2, 2.5), Eigen::Vector3d(-1, 0.8, 2.0)}) {
    double pixel[2];
    ProjectToPixel(intrinsics, camera.distortion.data(), p.data(), false, pixel);
    const auto projected = camera.Project(p);
    ASSERT_TRUE(projected);
    EXPECT_DOUBLE_EQ(projected->x(), pixel[0]);
    EXPECT_DOUBLE_EQ(projected->y(), pixel[1]);
  }
}

}  // namespace
}  // namespace zenith
