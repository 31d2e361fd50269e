#include "zenith/sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "zenith/geometry/robot_config.hpp"
#include "zenith/io/error.hpp"
#include "zenith/landmark/codec.hpp"

namespace zenith::sim {

namespace {

enum class Lens {
  kIdeal,        // 640x480, f = 400 px, no distortion (about 77 x 62 degrees)
  kWide,         // plumb_bob k1 -0.28, k2 0.09, f = 410 px (87 degrees across, 103 diagonal)
  kWideStrong,   // plumb_bob k1 -0.35, k2 0.12, f = 400 px (93 across, 106 diagonal)
  kRational110,  // rational_polynomial, f = 300 px (110 degrees across, 120 diagonal)
};

// A scenario: a lens, the illuminator, what else the ceiling holds and how the frame
// reaches the detector. The setters compose (a scenario of everything at once is the
// same calls as its parts).
struct Spec {
  const char* name;
  const char* description;
  Lens lens = Lens::kIdeal;
  double tilt_deg = 0.0;          // random direction
  double falloff_exponent = 3.0;  // cos^n of the angle off the axis
  bool lamps = false;             // tubes and downlights between the landmarks
  int sun_patches = 0;
  int specks = 0;
  int max_glows = 0;                               // 1 .. max_glows per frame
  bool leds = false;                               // led08 boards, emitting, dim
  int jpeg_min_quality = 0, jpeg_max_quality = 0;  // 0: no JPEG; uniform in [min, max]
  double speed_mps = 0.0;                          // along the robot's heading
  double max_exposure_ms = 0.0;                    // uniform in [1, max] ms when moving

  Spec(const char* n, const char* d) : name(n), description(d) {}
  Spec& WithLens(Lens l, double falloff) {
    lens = l;
    falloff_exponent = falloff;
    return *this;
  }
  Spec& Tilted(double degrees) {
    tilt_deg = degrees;
    return *this;
  }
  Spec& Falloff(double exponent) {
    falloff_exponent = exponent;
    return *this;
  }
  Spec& LampsSunSpecks() {
    lamps = true;
    sun_patches = 1;
    specks = 30;
    return *this;
  }
  Spec& Glows(int count) {
    max_glows = count;
    return *this;
  }
  Spec& Leds() {
    leds = lamps = true;  // the tubes are far brighter than the LEDs
    return *this;
  }
  Spec& Jpeg(int min_quality, int max_quality) {
    jpeg_min_quality = min_quality;
    jpeg_max_quality = max_quality;
    return *this;
  }
  Spec& Motion() {  // 1 m/s, 1-4 ms exposures
    speed_mps = 1.0;
    max_exposure_ms = 4.0;
    return *this;
  }
};

const std::vector<Spec>& Specs() {
  static const std::vector<Spec> specs = {
      Spec("level_clean", "level camera, distortion-free lens, clean ceiling"),
      Spec("tilt_3deg", "camera tilted 3 degrees (uneven floor), clean ceiling").Tilted(3.0),
      Spec("wide_lens",
           "wide-angle lens, plumb_bob k1 -0.28 k2 0.09 at f 410 px: corners compressed to 4-6 "
           "px pitch, unevenly along the axes, and dimmed")
          .WithLens(Lens::kWide, 3.0),
      Spec("wide_lens_strong", "plumb_bob k1 -0.35 k2 0.12 at f 400 px, cos^2 illuminator")
          .WithLens(Lens::kWideStrong, 2.0),
      Spec("rational_110",
           "rational_polynomial lens, 110 degrees across, 120 diagonal, cos^1.5 illuminator")
          .WithLens(Lens::kRational110, 1.5),
      Spec("illuminator_falloff", "narrow illuminator beam (cos^6): dim landmarks off-axis")
          .Falloff(6.0),
      Spec("glow", "one or two smooth glows (window light, lamp halo) up to half full scale")
          .Glows(2),
      Spec("lamps_sun_specks",
           "fluorescent tubes and downlights between the landmarks, a sunlight patch, 30 specks")
          .LampsSunSpecks(),
      Spec("clutter_glow", "lamps, sunlight, specks and glows together, wide-angle lens")
          .WithLens(Lens::kWide, 3.0)
          .LampsSunSpecks()
          .Glows(2),
      Spec("dim_leds",
           "80 mm LED boards, 10 mm LEDs: dots of 2-3 px peaking at 30-90 DN, tubes far brighter")
          .Leds(),
      Spec("dim_leds_jpeg", "dim LED boards as dim_leds, JPEG quality 70-95, a glow")
          .Leds()
          .Glows(1)
          .Jpeg(70, 95),
      Spec("jpeg_q70", "JPEG quality 70").Jpeg(70, 70),
      Spec("jpeg_q95", "JPEG quality 95").Jpeg(95, 95),
      Spec("motion_blur", "robot at 1 m/s turning at 0.5 rad/s, exposure 1-4 ms").Motion(),
      Spec("jpeg_motion", "JPEG quality 70 and motion blur (1 m/s, 1-4 ms)").Jpeg(70, 70).Motion(),
  };
  return specs;
}

const Spec& FindSpec(const std::string& name) {
  for (const Spec& s : Specs())
    if (name == s.name) return s;
  std::string known;
  for (const Spec& s : Specs()) known += std::string(known.empty() ? "" : ", ") + s.name;
  throw InputError("unknown scenario '" + name + "' (known: " + known + ")");
}

CameraModel MakeLens(Lens lens) {
  switch (lens) {
    case Lens::kIdeal:
      return MakeDefaultSimCamera();
    case Lens::kWide: {
      CameraModel c = MakeIdealCamera(640, 480, 410.0);
      c.distortion = {-0.28, 0.09, 0, 0, 0, 0, 0, 0};
      return c;
    }
    case Lens::kWideStrong: {
      CameraModel c = MakeIdealCamera(640, 480, 400.0);
      c.distortion = {-0.35, 0.12, 0, 0, 0, 0, 0, 0};
      return c;
    }
    case Lens::kRational110: {
      CameraModel c = MakeIdealCamera(640, 480, 300.0);
      c.distortion_model = DistortionModel::kRationalPolynomial;
      c.distortion = {0.15, 0.05, 0, 0, 0, 0.5, 0, 0};
      return c;
    }
  }
  return MakeDefaultSimCamera();
}

// 9 x 7 landmarks 1 m apart at 2.7-2.9 m, random yaw, random distinct valid IDs.
Scene MakeCeiling(const Spec& spec, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Scene scene;
  if (spec.leds) scene.map.landmark_types["led08"] = *BuiltInLandmarkType("led08");
  std::vector<int> ids = AllValidIds();
  std::shuffle(ids.begin(), ids.end(), rng);
  constexpr int kNx = 9, kNy = 7;
  constexpr double kSpacing = 1.0;
  for (int j = 0; j < kNy; ++j) {
    for (int i = 0; i < kNx; ++i) {
      MapLandmark l;
      l.id = ids[j * kNx + i];
      l.type = spec.leds ? "led08" : "default";
      l.x_m = i * kSpacing;
      l.y_m = j * kSpacing;
      l.z_m = 2.7 + 0.2 * unit(rng);
      l.yaw_rad = (2 * unit(rng) - 1) * M_PI;
      scene.map.landmarks.push_back(l);
    }
  }
  scene.map.reference_id = scene.map.landmarks.front().id;
  if (spec.lamps) {
    for (int j = 0; j + 1 < kNy; ++j) {
      for (int i = 0; i + 1 < kNx; ++i) {
        CeilingLamp lamp;
        // Off the centre of the gap, so that lamps come near landmarks in some frames.
        lamp.center_world_m = {(i + 0.3 + 0.4 * unit(rng)) * kSpacing,
                               (j + 0.3 + 0.4 * unit(rng)) * kSpacing, 2.92};
        if ((i + j) % 2 == 0) {
          lamp.shape = CeilingLamp::Shape::kTube;
          lamp.length_m = 0.6;
          lamp.yaw_rad = unit(rng) < 0.5 ? 0.0 : M_PI / 2;
        } else {
          lamp.shape = CeilingLamp::Shape::kDownlight;
        }
        scene.lamps.push_back(lamp);
      }
    }
  }
  return scene;
}

}  // namespace

const std::vector<std::string>& ScenarioNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const Spec& s : Specs()) n.push_back(s.name);
    return n;
  }();
  return names;
}

std::string ScenarioDescription(const std::string& name) { return FindSpec(name).description; }

Scenario MakeScenario(const std::string& name, int frame_count, std::uint64_t seed) {
  const Spec& spec = FindSpec(name);
  if (frame_count < 1) throw InputError("scenario '" + name + "': need at least one frame");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Scenario scenario;
  scenario.name = spec.name;
  scenario.description = spec.description;
  scenario.scene = MakeCeiling(spec, rng);
  scenario.camera = MakeLens(spec.lens);
  RobotConfig& robot = scenario.robot;
  robot.T_base_camera.translation() = Eigen::Vector3d(0, 0, 0.3);  // 2.4-2.6 m below
  for (int f = 0; f < frame_count; ++f) {
    ScenarioFrame frame;
    // Anywhere over the inner ceiling: the view (4 x 3 m and more) stays on landmarks.
    const double x = 1.5 + 5.0 * unit(rng), y = 1.5 + 3.0 * unit(rng);
    const double yaw = (2 * unit(rng) - 1) * M_PI;
    const double tilt = spec.tilt_deg * M_PI / 180, tilt_dir = 2 * M_PI * unit(rng);
    const Eigen::Isometry3d T_world_base =
        MakeBasePose(x, y, yaw, tilt * std::cos(tilt_dir), tilt * std::sin(tilt_dir));
    frame.T_world_camera = T_world_base * robot.T_base_camera;
    RenderOptions& r = frame.render;
    r.seed = seed * 1000003 + static_cast<std::uint64_t>(f);
    r.falloff_exponent = spec.falloff_exponent;
    r.sun_patches = spec.sun_patches;
    r.specks = spec.specks;
    r.glows = spec.max_glows ? 1 + static_cast<int>(unit(rng) * spec.max_glows) : 0;
    r.glow_level_dn = 128.0;
    if (spec.leds) {
      // LEDs of 10 mm at 2.5 m are 1.6 px: with blur, 2-3 px dots. The level is set so
      // that their peaks come out at 30-90 DN above the background.
      r.emitting_dots = true;
      r.blur_sigma_px = 0.7;
      r.dot_level_dn = 130.0 + 200.0 * unit(rng);
      r.background_dn = 6.0;
    }
    r.jpeg_quality = spec.jpeg_min_quality;
    if (spec.jpeg_max_quality > spec.jpeg_min_quality) {
      r.jpeg_quality += static_cast<int>(
          unit(rng) * (spec.jpeg_max_quality - spec.jpeg_min_quality + 1));  // [min, max]
    }
    if (spec.speed_mps > 0.0) {
      r.velocity_world_mps = spec.speed_mps * Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0);
      r.yaw_rate_radps = unit(rng) < 0.5 ? 0.5 : -0.5;
      r.exposure_time_s = 1e-3 * (1.0 + (spec.max_exposure_ms - 1.0) * unit(rng));
    }
    scenario.frames.push_back(frame);
  }
  return scenario;
}

}  // namespace zenith::sim
