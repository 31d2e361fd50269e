#include "zenith/sim/renderer.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

namespace zenith::sim {

bool RenderOptions::IsValid(std::string* why) const {
  auto fail = [why](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (supersampling < 1 || supersampling > 16) return fail("supersampling must be in 1..16");
  if (!(blur_sigma_px >= 0.0)) return fail("blur_sigma_px must be >= 0");
  if (!(reference_distance_m > 0.0)) return fail("reference_distance_m must be > 0");
  if (!(exposure >= 0.0)) return fail("exposure must be >= 0");
  if (!(read_noise_dn >= 0.0) || !(electrons_per_dn >= 0.0))
    return fail("noise levels must be >= 0");
  if (bit_depth != 8 && bit_depth != 10 && bit_depth != 12 && bit_depth != 16) {
    return fail("bit_depth must be 8, 10, 12 or 16");
  }
  if (sun_patches < 0 || specks < 0 || glows < 0) return fail("clutter counts must be >= 0");
  if (!(glow_level_dn >= 0.0)) return fail("glow_level_dn must be >= 0");
  if (!velocity_world_mps.allFinite() || !std::isfinite(yaw_rate_radps))
    return fail("velocity_world_mps and yaw_rate_radps must be finite");
  if (!(exposure_time_s >= 0.0) || exposure_time_s > 1.0)
    return fail("exposure_time_s must be in [0, 1] s");
  if (motion_samples < 1 || motion_samples > 64) return fail("motion_samples must be in 1..64");
  if (jpeg_quality < 0 || jpeg_quality > 100) return fail("jpeg_quality must be in 0..100");
  if (jpeg_quality > 0 && bit_depth != 8) return fail("jpeg_quality needs bit_depth 8");
  return true;
}

namespace {

// Jacobian of the pixel projection with respect to the camera-frame point.
Eigen::Matrix<double, 2, 3> ProjectionJacobian(const CameraModel& camera,
                                               const Eigen::Vector3d& p) {
  Eigen::Matrix<double, 2, 3> J;
  const double h = 1e-6 * std::max(1.0, p.norm());
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d dp = Eigen::Vector3d::Zero();
    dp[i] = h;
    J.col(i) = (*camera.Project(p + dp) - *camera.Project(p - dp)) / (2.0 * h);
  }
  return J;
}

bool InsideImage(const CameraModel& camera, const Eigen::Vector2d& px, double margin) {
  return px.x() >= margin && px.y() >= margin && px.x() <= camera.width_px - 1 - margin &&
         px.y() <= camera.height_px - 1 - margin;
}

// Adds `level` times the covered fraction of each pixel of the ellipse
// { center + M s : |s| <= 1 }.
void AddEllipse(cv::Mat& irradiance, const Eigen::Vector2d& center, const Eigen::Matrix2d& M,
                double level, int supersampling) {
  const double half_u = std::hypot(M(0, 0), M(0, 1));
  const double half_v = std::hypot(M(1, 0), M(1, 1));
  const int u0 = std::max(0, static_cast<int>(std::floor(center.x() - half_u - 0.5)));
  const int u1 =
      std::min(irradiance.cols - 1, static_cast<int>(std::ceil(center.x() + half_u + 0.5)));
  const int v0 = std::max(0, static_cast<int>(std::floor(center.y() - half_v - 0.5)));
  const int v1 =
      std::min(irradiance.rows - 1, static_cast<int>(std::ceil(center.y() + half_v + 0.5)));
  if (u0 > u1 || v0 > v1) return;
  const Eigen::Matrix2d M_inv = M.inverse();
  const double step = 1.0 / supersampling;
  const double weight = level / (supersampling * supersampling);
  for (int v = v0; v <= v1; ++v) {
    float* row = irradiance.ptr<float>(v);
    for (int u = u0; u <= u1; ++u) {
      int covered = 0;
      for (int sv = 0; sv < supersampling; ++sv) {
        for (int su = 0; su < supersampling; ++su) {
          const Eigen::Vector2d q(u - 0.5 + (su + 0.5) * step, v - 0.5 + (sv + 0.5) * step);
          if ((M_inv * (q - center)).squaredNorm() <= 1.0) ++covered;
        }
      }
      row[u] += static_cast<float>(covered * weight);
    }
  }
}

// True when the lens maps the normalized point monotonically from the centre (a
// polynomial distortion model folds back beyond its valid field: such points are not
// seen).
bool InsideValidField(const CameraModel& camera, const Eigen::Vector3d& p_camera) {
  if (p_camera.z() <= 0.0) return false;
  if (!camera.HasDistortion()) return true;
  const Eigen::Vector2d x = p_camera.head<2>() / p_camera.z();
  const double r = x.norm();
  if (r < 1e-9) return true;
  const Eigen::Vector2d a = camera.Distort(x), b = camera.Distort(x * (1.0 + 1e-4));
  return b.norm() > a.norm() && a.dot(x) > 0.0;
}

void DrawLamp(cv::Mat& lamps, const CeilingLamp& lamp, const CameraModel& camera,
              const Eigen::Isometry3d& T_camera_world, double level) {
  std::vector<Eigen::Vector2d> outline_m;  // in the lamp plane, lamp frame
  if (lamp.shape == CeilingLamp::Shape::kTube) {
    const double a = lamp.length_m / 2, b = lamp.width_m / 2;
    const Eigen::Vector2d corners[4] = {{-a, -b}, {a, -b}, {a, b}, {-a, b}};
    constexpr int kSegments = 16;  // edges bend under lens distortion
    for (int c = 0; c < 4; ++c) {
      for (int s = 0; s < kSegments; ++s) {
        outline_m.push_back(corners[c] + (corners[(c + 1) % 4] - corners[c]) * s / kSegments);
      }
    }
  } else {
    constexpr int kSides = 32;
    for (int s = 0; s < kSides; ++s) {
      const double phi = 2 * M_PI * s / kSides;
      outline_m.emplace_back(lamp.diameter_m / 2 * std::cos(phi),
                             lamp.diameter_m / 2 * std::sin(phi));
    }
  }
  const double c = std::cos(lamp.yaw_rad), s = std::sin(lamp.yaw_rad);
  std::vector<cv::Point> polygon;
  constexpr int kShift = 4;  // 1/16 pixel vertex precision
  for (const auto& q : outline_m) {
    const Eigen::Vector3d p_world =
        lamp.center_world_m + Eigen::Vector3d(c * q.x() - s * q.y(), s * q.x() + c * q.y(), 0);
    const Eigen::Vector3d p_camera = T_camera_world * p_world;
    if (!InsideValidField(camera, p_camera)) return;
    const auto px = camera.Project(p_camera);
    if (!px || std::abs(px->x()) > 1e5 || std::abs(px->y()) > 1e5) return;  // behind or far outside
    polygon.emplace_back(static_cast<int>(std::lround(px->x() * (1 << kShift))),
                         static_cast<int>(std::lround(px->y() * (1 << kShift))));
  }
  cv::fillPoly(lamps, std::vector<std::vector<cv::Point>>{polygon}, cv::Scalar(level), cv::LINE_8,
               kShift);
}

void AddSunPatch(cv::Mat& irradiance, std::mt19937_64& rng, double level) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double cu = unit(rng) * irradiance.cols, cv_ = unit(rng) * irradiance.rows;
  const double ru = (0.08 + 0.2 * unit(rng)) * irradiance.cols;
  const double rv = (0.05 + 0.15 * unit(rng)) * irradiance.rows;
  const double angle = unit(rng) * M_PI, edge = 0.3;  // soft edge, fraction of the radius
  const double ca = std::cos(angle), sa = std::sin(angle);
  const double reach = std::max(ru, rv) * (1 + edge);
  const int u0 = std::max(0, static_cast<int>(cu - reach)),
            u1 = std::min(irradiance.cols - 1, static_cast<int>(cu + reach));
  const int v0 = std::max(0, static_cast<int>(cv_ - reach)),
            v1 = std::min(irradiance.rows - 1, static_cast<int>(cv_ + reach));
  const double plateau = level * (0.6 + 0.4 * unit(rng));
  for (int v = v0; v <= v1; ++v) {
    float* row = irradiance.ptr<float>(v);
    for (int u = u0; u <= u1; ++u) {
      const double du = u - cu, dv = v - cv_;
      const double a = (ca * du + sa * dv) / ru, b = (-sa * du + ca * dv) / rv;
      const double rho = std::sqrt(a * a + b * b);  // 1 at the nominal boundary
      const double t = std::clamp((1 + edge - rho) / (2 * edge), 0.0, 1.0);
      row[u] += static_cast<float>(plateau * t * t * (3 - 2 * t));  // smoothstep
    }
  }
}

void AddSpeck(cv::Mat& irradiance, std::mt19937_64& rng, double level) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double cu = unit(rng) * (irradiance.cols - 1), cv_ = unit(rng) * (irradiance.rows - 1);
  const double sigma = 0.4 + 0.6 * unit(rng), peak = level * (0.4 + 0.6 * unit(rng));
  for (int v = std::max(0, int(cv_) - 3); v <= std::min(irradiance.rows - 1, int(cv_) + 3); ++v) {
    for (int u = std::max(0, int(cu) - 3); u <= std::min(irradiance.cols - 1, int(cu) + 3); ++u) {
      const double r2 = (u - cu) * (u - cu) + (v - cv_) * (v - cv_);
      irradiance.at<float>(v, u) += static_cast<float>(peak * std::exp(-r2 / (2 * sigma * sigma)));
    }
  }
}

// A smooth glow: a wide Gaussian (a lamp's halo) or a soft-edged rotated rectangle (a
// window's light on the ceiling), centred anywhere in the frame or just outside it.
void AddGlow(cv::Mat& irradiance, std::mt19937_64& rng, double level) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double w = irradiance.cols, h = irradiance.rows;
  const double cu = (unit(rng) * 1.2 - 0.1) * w, cv_ = (unit(rng) * 1.2 - 0.1) * h;
  const double peak = level * (0.5 + 0.5 * unit(rng));
  const bool window = unit(rng) < 0.5;
  const double angle = unit(rng) * M_PI, ca = std::cos(angle), sa = std::sin(angle);
  // Gaussian: sigma 15-40 % of the width. Window: half sizes 15-35 % of the width, an
  // edge (smoothstep) as wide as 50-100 % of the half size.
  const double sigma = (0.15 + 0.25 * unit(rng)) * w;
  const double half_a = (0.15 + 0.2 * unit(rng)) * w, half_b = (0.15 + 0.2 * unit(rng)) * w;
  const double edge = 0.5 + 0.5 * unit(rng);
  for (int v = 0; v < irradiance.rows; ++v) {
    float* row = irradiance.ptr<float>(v);
    for (int u = 0; u < irradiance.cols; ++u) {
      const double du = u - cu, dv = v - cv_;
      double value;
      if (!window) {
        value = std::exp(-(du * du + dv * dv) / (2 * sigma * sigma));
      } else {
        const double a = std::abs(ca * du + sa * dv) / half_a,
                     b = std::abs(-sa * du + ca * dv) / half_b;
        const auto soft = [edge](double x) {  // 1 inside, 0 beyond 1 + edge
          const double t = std::clamp((1 + edge - x) / (2 * edge), 0.0, 1.0);
          return t * t * (3 - 2 * t);
        };
        value = soft(a) * soft(b);
      }
      row[u] += static_cast<float>(peak * value);
    }
  }
}

// The camera pose at time t of the exposure (t = 0: the pose given).
Eigen::Isometry3d PoseDuringExposure(const Eigen::Isometry3d& T_world_camera,
                                     const RenderOptions& o, double t) {
  Eigen::Isometry3d T = T_world_camera;
  T.linear() =
      Eigen::AngleAxisd(o.yaw_rate_radps * t, Eigen::Vector3d::UnitZ()) * T_world_camera.linear();
  T.translation() += o.velocity_world_mps * t;
  return T;
}

// Dots at one pose, scaled by `weight`, into `irradiance`; with `truth`, the landmarks'
// ground truth at that pose.
void DrawDots(const Scene& scene, const CameraModel& camera,
              const Eigen::Isometry3d& T_world_camera, const RenderOptions& options, double weight,
              cv::Mat& irradiance, std::vector<LandmarkTruth>* truths) {
  const Eigen::Isometry3d T_camera_world = T_world_camera.inverse();
  for (const auto& landmark : scene.map.landmarks) {
    const LandmarkType* type = scene.map.FindType(landmark.type);
    if (!type) continue;
    const Eigen::Isometry3d T_camera_landmark = T_camera_world * landmark.T_world_landmark();
    LandmarkTruth truth;
    truth.id = landmark.id;
    truth.type = landmark.type;
    const Eigen::Vector3d center_C = T_camera_landmark.translation();
    if (center_C.z() <= 0.05 || !InsideValidField(camera, center_C)) continue;
    truth.center_px = *camera.Project(center_C);
    const Eigen::Vector3d axis_x_C = T_camera_landmark.linear().col(0);
    const Eigen::Vector3d axis_y_C = T_camera_landmark.linear().col(1);
    const Eigen::Matrix<double, 2, 3> J_center = ProjectionJacobian(camera, center_C);
    const Eigen::Vector2d x_dir = J_center * axis_x_C;
    truth.yaw_image_rad = std::atan2(x_dir.y(), x_dir.x());
    truth.pitch_px =
        0.5 * ((J_center * axis_x_C).norm() + (J_center * axis_y_C).norm()) * type->pitch_m;

    const std::uint16_t pattern = EncodePattern(landmark.id, type->mirrored);
    const double radius_m = type->dot_diameter_m / 2;
    bool all_cells_inside = true, any_dot_inside = false;
    for (int k = 0; k < kCellCount; ++k) {
      const Eigen::Vector3d cell_C = T_camera_landmark * type->CellCenter_L(CellOfBit(k));
      if (cell_C.z() <= 0.05 || !InsideValidField(camera, cell_C)) {
        all_cells_inside = false;
        continue;
      }
      const Eigen::Vector2d cell_px = *camera.Project(cell_C);
      const Eigen::Matrix<double, 2, 3> J = ProjectionJacobian(camera, cell_C);
      Eigen::Matrix2d M;
      M.col(0) = J * axis_x_C * radius_m;
      M.col(1) = J * axis_y_C * radius_m;
      const double radius_px = std::sqrt(std::abs(M.determinant()));
      truth.cells_px[k] = cell_px;
      truth.dot_radius_px = radius_px;
      const bool inside =
          InsideImage(camera, cell_px, radius_px + 2.0 * options.blur_sigma_px + 1.0);
      all_cells_inside = all_cells_inside && inside;
      if (!(pattern & (1u << k))) continue;
      DotTruth dot{k, cell_px, InsideImage(camera, cell_px, 0.0)};
      any_dot_inside = any_dot_inside || dot.in_image;
      truth.dots.push_back(dot);
      const double distance = cell_C.norm(), cos_off_axis = cell_C.z() / distance;
      const double distance_factor =
          options.emitting_dots ? 1.0 : std::pow(options.reference_distance_m / distance, 2);
      const double level =
          options.dot_level_dn * distance_factor * std::pow(cos_off_axis, options.falloff_exponent);
      if (weight > 0.0) AddEllipse(irradiance, cell_px, M, weight * level, options.supersampling);
    }
    truth.fully_visible = all_cells_inside;
    truth.partly_visible = !all_cells_inside && any_dot_inside;
    if (truths && (truth.fully_visible || truth.partly_visible))
      truths->push_back(std::move(truth));
  }
}

}  // namespace

RenderedFrame Render(const Scene& scene, const CameraModel& camera,
                     const Eigen::Isometry3d& T_world_camera, const RenderOptions& options) {
  RenderedFrame frame;
  const double scale = ((1 << options.bit_depth) - 1) / 255.0;  // 8-bit DN -> image DN
  cv::Mat irradiance(camera.height_px, camera.width_px, CV_32F, cv::Scalar(0));
  // The exposure's poses: one without motion, motion_samples spread evenly over it.
  const bool moving =
      options.exposure_time_s > 0.0 &&
      (options.velocity_world_mps.squaredNorm() > 0.0 || options.yaw_rate_radps != 0.0);
  const int samples = moving ? options.motion_samples : 1;
  const double weight = 1.0 / samples;
  // Ground truth at the pose given (the middle of the exposure).
  DrawDots(scene, camera, T_world_camera, options, moving ? 0.0 : 1.0, irradiance,
           &frame.landmarks);
  cv::Mat lamp_light;  // any lamp at any instant (a frame-sized buffer only with lamps)
  if (!scene.lamps.empty()) lamp_light = cv::Mat(irradiance.size(), CV_32F, cv::Scalar(0));
  cv::Mat dots, lamps;
  for (int i = 0; i < samples; ++i) {
    const double t = moving ? ((i + 0.5) / samples - 0.5) * options.exposure_time_s : 0.0;
    const Eigen::Isometry3d T = PoseDuringExposure(T_world_camera, options, t);
    if (moving) {
      dots.create(irradiance.size(), CV_32F);
      dots.setTo(0);
      DrawDots(scene, camera, T, options, 1.0, dots, nullptr);
    } else {
      dots = irradiance;  // drawn above
    }
    if (!scene.lamps.empty()) {
      lamps.create(irradiance.size(), CV_32F);
      lamps.setTo(0);
      const Eigen::Isometry3d T_camera_world = T.inverse();
      for (const auto& lamp : scene.lamps)
        DrawLamp(lamps, lamp, camera, T_camera_world, lamp.level_dn);
      cv::max(dots, lamps, dots);
      cv::max(lamp_light, lamps, lamp_light);
    }
    if (moving) cv::scaleAdd(dots, weight, irradiance, irradiance);
  }
  if (!scene.lamps.empty()) {
    // A cell whose dot (with blur) touches a lamp is lost in the glare.
    for (auto& truth : frame.landmarks) {
      const int reach =
          static_cast<int>(std::ceil(truth.dot_radius_px + 3.0 * options.blur_sigma_px + 1.0));
      for (const auto& c : truth.cells_px) {
        const int u0 = static_cast<int>(c.x()), v0 = static_cast<int>(c.y());
        for (int v = std::max(0, v0 - reach);
             v <= std::min(lamp_light.rows - 1, v0 + reach) && !truth.occluded; ++v) {
          for (int u = std::max(0, u0 - reach); u <= std::min(lamp_light.cols - 1, u0 + reach);
               ++u) {
            if (lamp_light.at<float>(v, u) > 0.0f) {
              truth.occluded = true;
              break;
            }
          }
        }
      }
      if (truth.occluded) truth.fully_visible = false;
    }
  }
  std::mt19937_64 rng(options.seed);
  for (int i = 0; i < options.sun_patches; ++i) AddSunPatch(irradiance, rng, options.sun_level_dn);
  for (int i = 0; i < options.specks; ++i) AddSpeck(irradiance, rng, options.speck_level_dn);
  for (int i = 0; i < options.glows; ++i) AddGlow(irradiance, rng, options.glow_level_dn);

  irradiance += cv::Scalar(options.background_dn);
  if (options.blur_sigma_px > 0.0) {
    cv::GaussianBlur(irradiance, irradiance, cv::Size(0, 0), options.blur_sigma_px,
                     options.blur_sigma_px, cv::BORDER_REPLICATE);
  }
  irradiance *= options.exposure * scale;

  cv::RNG noise_rng(options.seed * 0x9E3779B97F4A7C15ull + 1);
  if (options.electrons_per_dn > 0.0) {
    cv::Mat sigma, gaussian(irradiance.size(), CV_32F);
    cv::max(irradiance, 0.0, sigma);
    cv::sqrt(sigma * (scale / options.electrons_per_dn), sigma);
    noise_rng.fill(gaussian, cv::RNG::NORMAL, 0.0, 1.0);
    irradiance += gaussian.mul(sigma);
  }
  if (options.read_noise_dn > 0.0) {
    cv::Mat gaussian(irradiance.size(), CV_32F);
    noise_rng.fill(gaussian, cv::RNG::NORMAL, 0.0, options.read_noise_dn * scale);
    irradiance += gaussian;
  }
  const double full_scale = (1 << options.bit_depth) - 1;
  cv::min(irradiance, full_scale, irradiance);
  irradiance.convertTo(frame.image,
                       options.bit_depth == 8 ? CV_8U : CV_16U);  // rounds, clamps at 0
  if (options.jpeg_quality > 0) {
    std::vector<unsigned char> bytes;
    cv::imencode(".jpg", frame.image, bytes, {cv::IMWRITE_JPEG_QUALITY, options.jpeg_quality});
    frame.image = cv::imdecode(bytes, cv::IMREAD_GRAYSCALE);
  }
  return frame;
}

}  // namespace zenith::sim
