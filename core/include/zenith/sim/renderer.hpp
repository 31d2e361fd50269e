// Renders what an upward-looking IR camera sees of a simulated ceiling, with ground truth.
//
// Steps: dots as supersampled ellipses (each dot's projection linearised at its centre,
// which keeps the ellipse centroid at the projected dot centre), lamps as projected
// polygons, both averaged over the exposure when the camera moves (motion blur); then
// image-space sunlight patches, bright specks and smooth glows, background, optical blur
// (Gaussian PSF), exposure, shot and read noise, saturation, quantisation and, on
// request, JPEG compression.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "zenith/camera_model/camera_model.hpp"
#include "zenith/sim/scene.hpp"

namespace zenith::sim {

struct RenderOptions {
  // Sub-samples per pixel side for dot coverage; 4 gives coverage within 1/16 of a pixel.
  int supersampling = 4;
  // Standard deviation of the Gaussian optical blur; 0 disables it.
  double blur_sigma_px = 0.6;
  // Levels are in 8-bit DN and scale with bit_depth.
  double background_dn = 10.0;
  // Brightness of a dot on the optical axis at reference_distance_m. Retro-reflected
  // light falls with the square of the distance and with cos^falloff_exponent of the
  // angle off the optical axis (illuminator beam and lens vignetting).
  double dot_level_dn = 200.0;
  double reference_distance_m = 2.5;
  double falloff_exponent = 3.0;
  // Dots that emit (IR LED boards) instead of reflecting the illuminator: their
  // radiance does not fall with distance (a farther LED covers fewer pixels, so its
  // flux still does), only with cos^falloff_exponent of the angle (the LED's beam).
  bool emitting_dots = false;
  double exposure = 1.0;  // multiplies every level (exposure time x gain)
  double read_noise_dn = 2.0;
  // Shot noise: variance = signal / electrons_per_dn. 0 disables it.
  double electrons_per_dn = 0.0;
  int bit_depth = 8;  // 8 gives CV_8UC1; 10, 12 or 16 give CV_16UC1
  // Image-space clutter.
  int sun_patches = 0;         // soft bright patches of sunlight
  double sun_level_dn = 70.0;  // their plateau above background
  int specks = 0;              // small bright specks (glints, hot pixels)
  double speck_level_dn = 180.0;
  // Smooth glows (a window, a lamp's halo on the ceiling): wide Gaussians or soft-edged
  // window shapes spanning a third of the frame or more, peaking at 50-100 % of
  // glow_level_dn above the background.
  int glows = 0;
  double glow_level_dn = 120.0;
  // Motion blur: the camera moves during the exposure at this velocity (world frame) and
  // yaw rate (about world +z); dots and lamps are averaged over motion_samples poses
  // spread over exposure_time_s, centred on the pose given (the ground truth's).
  Eigen::Vector3d velocity_world_mps = Eigen::Vector3d::Zero();
  double yaw_rate_radps = 0.0;
  double exposure_time_s = 0.0;
  int motion_samples = 8;
  // JPEG quality 1-100 (8-bit images): the frame goes through an encoder and back, as
  // from a camera or a recording that stores JPEG. 0: none.
  int jpeg_quality = 0;
  std::uint64_t seed = 1;  // same seed, same image

  bool IsValid(std::string* why) const;
};

struct DotTruth {
  int cell = 0;                                         // bit index x + 4y
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();  // projected dot centre
  bool in_image = false;
};

struct LandmarkTruth {
  int id = 0;
  std::string type;
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();  // projected grid centre
  double yaw_image_rad = 0.0;  // angle of +X in the image, from +u towards +v
  double pitch_px = 0.0;       // mean image distance of neighbouring cells
  bool fully_visible =
      false;              // every cell inside the image (with its dot and blur), none under a lamp
  bool occluded = false;  // a lamp's light covers or touches a cell
  bool partly_visible = false;               // some dot inside the image, but not all cells
  std::vector<DotTruth> dots;                // the dots the landmark carries, in bit order
  std::array<Eigen::Vector2d, 16> cells_px;  // projected centre of every cell
  double dot_radius_px = 0.0;
};

struct RenderedFrame {
  cv::Mat image;
  std::vector<LandmarkTruth> landmarks;  // landmarks at least partly visible
};

RenderedFrame Render(const Scene& scene, const CameraModel& camera,
                     const Eigen::Isometry3d& T_world_camera, const RenderOptions& options);

}  // namespace zenith::sim
