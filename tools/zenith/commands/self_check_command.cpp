// zenith self-check: exercises the installed pipeline end to end on a rendered frame.
#include <chrono>
#include <cmath>
#include <iostream>

#include "cli.hpp"
#include "commands.hpp"
#include "zenith/detect/detector.hpp"
#include "zenith/geometry/robot_config.hpp"
#include "zenith/sim/renderer.hpp"
#include "zenith/version.hpp"

namespace zenith::cli {

namespace {

int RunSelfCheck(const ParsedArgs&) {
  int failed = 0;
  const auto report = [&](bool ok, const std::string& what) {
    std::cout << (ok ? "  ok    " : "  FAIL  ") << what << "\n";
    failed += ok ? 0 : 1;
  };
  std::cout << "zenith " << kVersion << " self-check\n";

  int round_trips = 0;
  for (int id : AllValidIds()) {
    round_trips += DecodePattern(EncodePattern(id, false), false).id == id &&
                   DecodePattern(EncodePattern(id, true), true).id == id;
  }
  report(round_trips == kValidIdCount,
         "landmark codec: " + std::to_string(round_trips) + " of 4095 IDs round-trip");

  sim::GridSceneOptions scene_options;
  scene_options.size_x_m = 2.0;
  scene_options.size_y_m = 2.0;
  const sim::Scene scene = sim::MakeGridScene(scene_options);
  const CameraModel camera = sim::MakeDefaultSimCamera();
  sim::RenderOptions render;
  render.specks = 10;
  const Eigen::Isometry3d T_world_camera = MakeBasePose(1.0, 1.0, 0.3);
  const sim::RenderedFrame frame = sim::Render(scene, camera, T_world_camera, render);
  int visible = 0;
  for (const auto& l : frame.landmarks) visible += l.fully_visible;

  detect::Detector detector;
  detector.SetMap(scene.map);
  const auto start = std::chrono::steady_clock::now();
  const detect::DetectionResult result = detector.Detect(frame.image);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  int correct = 0;
  double worst_px = 0.0;
  for (const auto& d : result.landmarks) {
    for (const auto& l : frame.landmarks) {
      if (l.id == d.id) {
        ++correct;
        worst_px = std::max(worst_px, (l.center_px - d.center_px).norm());
      }
    }
  }
  report(visible > 0 && correct == visible &&
             result.landmarks.size() == static_cast<std::size_t>(correct),
         "simulated frame: " + std::to_string(correct) + " of " + std::to_string(visible) +
             " visible landmarks detected, worst centre error " + std::to_string(worst_px) +
             " px, " + std::to_string(ms) + " ms");
  std::cout << (failed ? "self-check FAILED\n" : "self-check passed\n");
  return failed ? 1 : 0;
}

}  // namespace

std::vector<CommandSpec> SelfCheckCommands() {
  return {{"self-check",
           "check that codec, simulator and detector work on this machine",
           "",
           false,
           {},
           "Renders a simulated ceiling, detects it back and compares with the ground truth.",
           RunSelfCheck}};
}

}  // namespace zenith::cli
