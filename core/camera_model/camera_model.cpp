#include "zenith/camera_model/camera_model.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>

#include "io/yaml_util.hpp"
#include "zenith/camera_model/projection.hpp"
#include "zenith/io/error.hpp"
#include "zenith/io/files.hpp"

namespace zenith {

const char* ToString(DistortionModel model) {
  switch (model) {
    case DistortionModel::kNone:
      return "none";
    case DistortionModel::kPlumbBob:
      return "plumb_bob";
    case DistortionModel::kRationalPolynomial:
      return "rational_polynomial";
  }
  return "unknown";
}

bool CameraModel::IsValid(std::string* why) const {
  auto fail = [why](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (width_px <= 0 || height_px <= 0) return fail("image_width and image_height must be positive");
  for (double v : {fx_px, fy_px, cx_px, cy_px, skew_px}) {
    if (!std::isfinite(v)) return fail("camera_matrix holds a non-finite value");
  }
  if (fx_px <= 0.0 || fy_px <= 0.0) return fail("focal lengths fx, fy must be positive");
  for (double d : distortion) {
    if (!std::isfinite(d)) return fail("distortion_coefficients hold a non-finite value");
  }
  return true;
}

bool CameraModel::HasDistortion() const {
  if (distortion_model == DistortionModel::kNone) return false;
  for (double d : distortion) {
    if (d != 0.0) return true;
  }
  return false;
}

Eigen::Vector2d CameraModel::Distort(const Eigen::Vector2d& p) const {
  if (distortion_model == DistortionModel::kNone) return p;
  Eigen::Vector2d distorted;
  DistortNormalized(distortion.data(), p.x(), p.y(), &distorted.x(), &distorted.y(),
                    distortion_model == DistortionModel::kRationalPolynomial);
  return distorted;
}

Eigen::Vector2d CameraModel::NormalizedToPixel(const Eigen::Vector2d& p) const {
  return {fx_px * p.x() + skew_px * p.y() + cx_px, fy_px * p.y() + cy_px};
}

Eigen::Vector2d CameraModel::PixelToNormalized(const Eigen::Vector2d& px) const {
  const double y = (px.y() - cy_px) / fy_px;
  return {(px.x() - cx_px - skew_px * y) / fx_px, y};
}

std::optional<Eigen::Vector2d> CameraModel::Project(const Eigen::Vector3d& p) const {
  if (p.z() <= 0.0) return std::nullopt;
  return NormalizedToPixel(Distort(p.head<2>() / p.z()));
}

Eigen::Vector2d CameraModel::Undistort(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d target = PixelToNormalized(pixel);
  if (!HasDistortion()) return target;
  // Gauss-Newton on Distort(x) = target, starting at the target; converges in a few
  // steps for any lens that calibration can represent.
  Eigen::Vector2d x = target;
  constexpr double kStep = 1e-7;
  for (int iteration = 0; iteration < 20; ++iteration) {
    const Eigen::Vector2d f = Distort(x) - target;
    if (f.squaredNorm() < 1e-26) break;
    Eigen::Matrix2d J;
    J.col(0) = (Distort(x + Eigen::Vector2d(kStep, 0)) - Distort(x - Eigen::Vector2d(kStep, 0))) /
               (2 * kStep);
    J.col(1) = (Distort(x + Eigen::Vector2d(0, kStep)) - Distort(x - Eigen::Vector2d(0, kStep))) /
               (2 * kStep);
    x -= J.partialPivLu().solve(f);
  }
  return x;
}

CameraModel MakeIdealCamera(int width_px, int height_px, double focal_px) {
  CameraModel c;
  c.width_px = width_px;
  c.height_px = height_px;
  c.fx_px = c.fy_px = focal_px;
  c.cx_px = (width_px - 1) / 2.0;
  c.cy_px = (height_px - 1) / 2.0;
  c.distortion_model = DistortionModel::kPlumbBob;
  return c;
}

namespace {

std::vector<double> ReadMatrix(const std::string& src, const YAML::Node& root,
                               const std::string& key, int rows, int cols_min, int cols_max) {
  const YAML::Node m = yaml::Required(src, root, key);
  const long long r = yaml::ToInteger(src, yaml::Required(src, m, "rows"), key + ".rows");
  const long long c = yaml::ToInteger(src, yaml::Required(src, m, "cols"), key + ".cols");
  const YAML::Node data = yaml::Required(src, m, "data");
  if (r != rows || c < cols_min || c > cols_max) {
    yaml::Fail(src, m, key,
               std::to_string(rows) + " rows and " + std::to_string(cols_min) +
                   (cols_min == cols_max ? "" : " to " + std::to_string(cols_max)) + " columns");
  }
  if (!data.IsSequence() || static_cast<long long>(data.size()) != r * c) {
    yaml::Fail(src, data, key + ".data", std::to_string(r * c) + " numbers");
  }
  std::vector<double> values;
  for (const auto& v : data) values.push_back(yaml::ToDouble(src, v, key + ".data"));
  return values;
}

}  // namespace

CameraModel MakeCameraModel(int width_px, int height_px, const std::array<double, 9>& K,
                            const std::vector<double>& D, const std::string& distortion_model,
                            const std::string& src) {
  if (K[3] != 0.0 || K[6] != 0.0 || K[7] != 0.0 || K[8] != 1.0) {
    throw InputError(src + ": camera matrix: expected [fx, s, cx, 0, fy, cy, 0, 0, 1]");
  }
  CameraModel c;
  c.width_px = width_px;
  c.height_px = height_px;
  c.fx_px = K[0];
  c.skew_px = K[1];
  c.cx_px = K[2];
  c.fy_px = K[4];
  c.cy_px = K[5];
  std::size_t max_coefficients = 5;
  if (distortion_model == "plumb_bob" || distortion_model.empty()) {
    c.distortion_model = DistortionModel::kPlumbBob;
  } else if (distortion_model == "rational_polynomial") {
    c.distortion_model = DistortionModel::kRationalPolynomial;
    max_coefficients = 8;
  } else {
    throw InputError(src + ": distortion_model: expected plumb_bob or rational_polynomial, got '" +
                     distortion_model + "'");
  }
  if (D.size() > max_coefficients) {
    throw InputError(src + ": " + std::to_string(D.size()) + " distortion coefficients for " +
                     (distortion_model.empty() ? "plumb_bob" : distortion_model) +
                     " (expected at most " + std::to_string(max_coefficients) + ")");
  }
  for (std::size_t i = 0; i < D.size(); ++i) c.distortion[i] = D[i];
  std::string why;
  if (!c.IsValid(&why)) throw InputError(src + ": " + why);
  return c;
}

CameraModel ParseCameraInfo(const std::string& text, const std::string& src) {
  const YAML::Node root = yaml::Parse(src, text);
  if (!root.IsMap()) throw InputError(src + ": expected a ROS camera_info YAML mapping");
  const int width = static_cast<int>(
      yaml::ToInteger(src, yaml::Required(src, root, "image_width"), "image_width"));
  const int height = static_cast<int>(
      yaml::ToInteger(src, yaml::Required(src, root, "image_height"), "image_height"));
  const auto K = ReadMatrix(src, root, "camera_matrix", 3, 3, 3);
  if (K[3] != 0.0 || K[6] != 0.0 || K[7] != 0.0 || K[8] != 1.0) {
    yaml::Fail(src, root["camera_matrix"], "camera_matrix", "[fx, s, cx, 0, fy, cy, 0, 0, 1]");
  }
  const std::string model = root["distortion_model"]
                                ? yaml::ToString(src, root["distortion_model"], "distortion_model")
                                : "plumb_bob";
  if (model != "plumb_bob" && model != "rational_polynomial") {
    yaml::Fail(src, root["distortion_model"], "distortion_model",
               "plumb_bob or rational_polynomial");
  }
  std::vector<double> D;
  if (root["distortion_coefficients"]) {
    D = ReadMatrix(src, root, "distortion_coefficients", 1, 0,
                   model == "rational_polynomial" ? 8 : 5);
  }
  std::array<double, 9> k{};
  std::copy(K.begin(), K.end(), k.begin());
  CameraModel c = MakeCameraModel(width, height, k, D, model, src);
  if (root["camera_name"]) c.name = yaml::ToString(src, root["camera_name"], "camera_name");
  return c;
}

CameraModel LoadCameraInfo(const std::string& path) {
  return ParseCameraInfo(ReadFile(path), path);
}

std::string SerializeCameraInfo(const CameraModel& c, const std::string& extra_yaml) {
  const auto n = [](double v) { return FormatDouble(v); };
  const int count = c.distortion_model == DistortionModel::kRationalPolynomial ? 8 : 5;
  std::ostringstream out;
  out << "image_width: " << c.width_px << "\n"
      << "image_height: " << c.height_px << "\n"
      << "camera_name: " << c.name << "\n"
      << "camera_matrix: {rows: 3, cols: 3, data: [" << n(c.fx_px) << ", " << n(c.skew_px) << ", "
      << n(c.cx_px) << ", 0, " << n(c.fy_px) << ", " << n(c.cy_px) << ", 0, 0, 1]}\n"
      << "distortion_model: "
      << (c.distortion_model == DistortionModel::kRationalPolynomial ? "rational_polynomial"
                                                                     : "plumb_bob")
      << "\n"
      << "distortion_coefficients: {rows: 1, cols: " << count << ", data: [";
  for (int i = 0; i < count; ++i) out << (i ? ", " : "") << n(c.distortion[i]);
  out << "]}\n"
      << "rectification_matrix: {rows: 3, cols: 3, data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}\n"
      << "projection_matrix: {rows: 3, cols: 4, data: [" << n(c.fx_px) << ", " << n(c.skew_px)
      << ", " << n(c.cx_px) << ", 0, 0, " << n(c.fy_px) << ", " << n(c.cy_px)
      << ", 0, 0, 0, 1, 0]}\n"
      << extra_yaml;
  return out.str();
}

void SaveCameraInfo(const CameraModel& camera, const std::string& path,
                    const std::string& extra_yaml) {
  std::string why;
  if (!camera.IsValid(&why))
    throw InputError(path + ": refusing to write an invalid calibration: " + why);
  WriteFileAtomic(path, SerializeCameraInfo(camera, extra_yaml));
}

bool SameProjection(const CameraModel& a, const CameraModel& b) {
  return a.width_px == b.width_px && a.height_px == b.height_px && a.fx_px == b.fx_px &&
         a.fy_px == b.fy_px && a.cx_px == b.cx_px && a.cy_px == b.cy_px && a.skew_px == b.skew_px &&
         a.distortion_model == b.distortion_model && a.distortion == b.distortion;
}

}  // namespace zenith
